// gridscand and systemd's notify protocol, through a real NOTIFY_SOCKET the test binds: READY=1
// once the devices are open and the sockets bound (a request right after it is answered), STATUS=
// lines that follow a scan, WATCHDOG=1 from the acquisition loop when $WATCHDOG_USEC asks for it,
// and STOPPING=1 at SIGTERM before a clean exit.
#include <gtest/gtest.h>
#include <signal.h>

#include "tests/daemon/gridscand/gridscand_fixture.h"
#include "tests/support/test_dir.h"

namespace gridscan::testing {
namespace {

bool anyHas(const std::vector<std::string>& messages, const std::string& text) {
  for (const std::string& m : messages)
    if (m.find(text) != std::string::npos) return true;
  return false;
}

TEST(Gridscand, TellsSystemdReadyStatusWatchdogAndStopping) {
  const auto dir = freshTestDir();
  Daemon daemon(dir, "", 400000);  // WatchdogSec=0.4s: keep-alives every 0.2 s
  ASSERT_TRUE(daemon.ready());
  NotifySocket& notify = daemon.notify();
  EXPECT_TRUE(anyHas(notify.received(), "READY=1\nSTATUS=idle, 0 patches stored"));
  EXPECT_TRUE(anyHas(notify.received(), "STATUS=opening the store and the devices"));
  client::Client client(daemon.control());
  EXPECT_EQ(client.status()["state"], "idle") << "READY=1 means it serves";

  EXPECT_TRUE(notify.waitFor("WATCHDOG=1")) << "keep-alives while idle";
  const std::uint64_t scan = client.scan(2);
  ASSERT_TRUE(waitUntilIdle(client));
  EXPECT_TRUE(notify.waitFor("STATUS=idle, 2 patches stored"));
  EXPECT_TRUE(
      anyHas(notify.received(), "STATUS=scan " + std::to_string(scan) + ": 2 of 2 views captured"));
  EXPECT_TRUE(notify.waitFor("WATCHDOG=1")) << "and after the scan";

  ASSERT_EQ(::kill(daemon.process().pid(), SIGTERM), 0);
  EXPECT_TRUE(notify.waitFor("STOPPING=1"));
  EXPECT_EQ(daemon.process().wait(kPatience), 0) << daemon.process().output();
}

TEST(Gridscand, WithoutWatchdogUsecItSendsNoKeepAlives) {
  const auto dir = freshTestDir();
  Daemon daemon(dir);
  ASSERT_TRUE(daemon.ready());
  client::Client client(daemon.control());
  ASSERT_NE(scanAndWait(client, 1), 0u);
  ASSERT_EQ(::kill(daemon.process().pid(), SIGTERM), 0);
  EXPECT_TRUE(daemon.notify().waitFor("STOPPING=1"));
  EXPECT_FALSE(anyHas(daemon.notify().received(), "WATCHDOG=1"));
}

}  // namespace
}  // namespace gridscan::testing
