// The virtual rig's control protocol: what a projector in another process sends and what the
// simcam answers.
#include <gtest/gtest.h>

#include <string>

#include "pipeline/core/error.h"
#include "sim/virtual_rig/control_protocol.h"

namespace gridscan::sim::control {
namespace {

TEST(ControlProtocol, RequestsRoundTrip) {
  Request show;
  show.seq = 7;
  show.command = Request::Command::kShow;
  show.pattern = 11;
  show.view = 2;
  EXPECT_EQ(formatRequest(show), "7 show 11 2");
  const Request back = parseRequest("7 show 11 2\n");
  EXPECT_EQ(back.seq, 7u);
  EXPECT_EQ(back.command, Request::Command::kShow);
  EXPECT_EQ(back.pattern, 11);
  EXPECT_EQ(back.view, 2);

  const Request dark = parseRequest("8 show dark 0");
  EXPECT_FALSE(dark.pattern);
  EXPECT_EQ(formatRequest(dark), "8 show dark 0");

  const Request load = parseRequest("9 load het:steps=4;periods=20,22,24");
  EXPECT_EQ(load.command, Request::Command::kLoad);
  EXPECT_EQ(load.sequence, "het:steps=4;periods=20,22,24");
  EXPECT_EQ(parseRequest("10 status").command, Request::Command::kStatus);
  Request run;
  run.seq = 11;
  run.command = Request::Command::kRun;
  run.exposure_us = 8000;
  run.period_us = 10000;
  run.view = 2;
  EXPECT_EQ(formatRequest(run), "11 run 8000 10000 2");
  const Request run_back = parseRequest("11 run 8000 10000 2");
  EXPECT_EQ(run_back.command, Request::Command::kRun);
  EXPECT_EQ(run_back.exposure_us, 8000);
  EXPECT_EQ(run_back.period_us, 10000);
  EXPECT_EQ(run_back.view, 2);
}

TEST(ControlProtocol, RepliesRoundTrip) {
  const Reply ok = parseReply("3 ok pattern=1 view=0");
  EXPECT_TRUE(ok.ok);
  EXPECT_EQ(ok.seq, 3u);
  EXPECT_EQ(ok.text, "pattern=1 view=0");
  EXPECT_EQ(formatReply(ok), "3 ok pattern=1 view=0");
  const Reply error = parseReply("4 error virtual rig: view 9 is outside 0..2");
  EXPECT_FALSE(error.ok);
  EXPECT_EQ(error.text, "virtual rig: view 9 is outside 0..2");
}

TEST(ControlProtocol, MalformedMessagesAreRefusedSayingWhy) {
  EXPECT_THROW(parseRequest("show 1 0"), Error);
  EXPECT_THROW(parseRequest("1 show -1 0"), Error);
  EXPECT_THROW(parseRequest("1 show 1"), Error);
  EXPECT_THROW(parseRequest("1 show 1 0 extra"), Error);
  EXPECT_THROW(parseRequest("1 load"), Error);
  try {
    parseRequest("5 blink 3");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "simcam control message '5 blink 3': unknown command 'blink' (known: load, "
                 "show, run, status)");
  }
  const auto runError = [](const char* datagram) {
    try {
      parseRequest(datagram);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(
      runError("7 run 10000 5000 0"),
      "simcam control message '7 run 10000 5000 0': run's exposure is longer than its period");
  EXPECT_EQ(runError("7 run 0 5000 0"),
            "simcam control message '7 run 0 5000 0': run needs a positive exposure in "
            "microseconds");
  EXPECT_EQ(runError("7 run 100 -5 0"),
            "simcam control message '7 run 100 -5 0': run needs a positive period in microseconds");
  EXPECT_EQ(runError("7 run 100 200"),
            "simcam control message '7 run 100 200': run needs a view number");
  EXPECT_EQ(runError("7 run 100 200 0 1"),
            "simcam control message '7 run 100 200 0 1': run takes three arguments");
  EXPECT_EQ(runError("7 run 1e3 2000 0"),
            "simcam control message '7 run 1e3 2000 0': run needs a positive exposure in "
            "microseconds");
  EXPECT_EQ(requestNumber("5 blink 3"), 5u);
  EXPECT_EQ(requestNumber("blink"), 0u);
  EXPECT_THROW(parseReply("1 maybe"), Error);
}

}  // namespace
}  // namespace gridscan::sim::control
