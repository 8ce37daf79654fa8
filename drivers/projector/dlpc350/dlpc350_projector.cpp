#include "drivers/projector/dlpc350/dlpc350_projector.h"

#include <chrono>
#include <thread>

#include "pipeline/core/error.h"

namespace gridscan::drivers::dlpc350 {
namespace {

// Validation runs on the device after the LUT_VALID write; it is polled this often, this long.
constexpr auto kValidationPoll = std::chrono::milliseconds(10);
constexpr int kValidationPolls = 200;

}  // namespace

Dlpc350Projector::Dlpc350Projector(std::string_view argument)
    : Projector("dlpc350:" + std::string(argument), ProjectorModes{false, true}),
      uri_(parseDlpc350Uri(argument, id())),
      usb_(uri_.bus, uri_.ports, uri_.timeout, id()) {}

Dlpc350Projector::~Dlpc350Projector() {
  if (started()) stopQuietly();
}

void Dlpc350Projector::doLoad(const PatternSequence& sequence) {
  flash_ = mapToFlash(sequence, uri_.first_image, uri_.leds, id());
}

void Dlpc350Projector::doStart() {
  try {
    write(kPatternStartStop, oneByte(SequenceAction::kStop));
    write(kDisplayMode, oneByte(DisplayMode::kPattern));
    write(kPatternSource, oneByte(PatternSource::kFlash));
    write(kPatternTriggerMode, oneByte(TriggerMode::kInternalOrExternal));
    // Active high, rising at the exposure's start and falling at its end.
    write(kTriggerOut1, triggerOut1Payload(false, kNoDelay, kNoDelay));
    const std::vector<std::uint8_t> count = read(kImagesInFlash);
    const int last = flash_.images.back();
    if (count[0] <= last)
      throw Error(id() + ": the sequence needs flash images " +
                  std::to_string(flash_.images.front()) + ".." + std::to_string(last) +
                  ", and the DLPC350's flash holds " + std::to_string(count[0]) + " images");
  } catch (const Error&) {
    stopQuietly();
    throw;
  }
}

void Dlpc350Projector::doStop() {
  write(kPatternStartStop, oneByte(SequenceAction::kStop));
}

void Dlpc350Projector::doRun(const RunTiming& timing) {
  if (const auto problem = timingProblem(timing.exposure, timing.period))
    throw Error(id() + ": run timing: " + *problem);
  try {
    setUpRun(timing);
  } catch (const Error&) {
    stopQuietly();
    throw;
  }
}

void Dlpc350Projector::setUpRun(const RunTiming& timing) {
  const int count = int(flash_.entries.size());
  // The sequence must be stopped while it is configured.
  write(kPatternStartStop, oneByte(SequenceAction::kStop));
  write(kPatternConfig, patternConfigPayload(count, false, count, int(flash_.images.size())));
  write(kExposurePeriod, exposurePeriodPayload(timing.exposure, timing.period));
  writeMailbox(Mailbox::kImageIndex, imageLutData(flash_.images));
  writeMailbox(Mailbox::kPatternLut, patternLutData(flash_.entries));
  validate();
  write(kPatternStartStop, oneByte(SequenceAction::kStart));
}

void Dlpc350Projector::writeMailbox(Mailbox mailbox, const std::vector<std::uint8_t>& data) {
  write(kMailboxControl, oneByte(mailbox));
  write(kMailboxAddress, oneByte(0));
  write(kMailboxData, data);
  write(kMailboxControl, oneByte(Mailbox::kClosed));
}

void Dlpc350Projector::validate() {
  write(kLutValidate, oneByte(0));
  for (int poll = 0; poll < kValidationPolls; ++poll) {
    const std::uint8_t status = read(kLutValidate)[0];
    if (status & kValidationBusy) {
      std::this_thread::sleep_for(kValidationPoll);
      continue;
    }
    const std::string problems = validationProblems(status);
    if (!problems.empty())
      throw Error(id() + ": the DLPC350 found the pattern sequence invalid (" +
                  commandText(kLutValidate) + " status 0x" + hexText(oneByte(status)) +
                  "): " + problems);
    return;
  }
  throw Error(id() + ": the DLPC350 was still validating the pattern sequence after " +
              std::to_string(kValidationPolls * kValidationPoll.count()) + " ms");
}

void Dlpc350Projector::pause() {
  if (!started()) throw Error(id() + ": pause while stopped");
  write(kPatternStartStop, oneByte(SequenceAction::kPause));
}

void Dlpc350Projector::resume() {
  if (!started()) throw Error(id() + ": resume while stopped");
  write(kPatternStartStop, oneByte(SequenceAction::kStart));
}

void Dlpc350Projector::stopQuietly() {
  try {
    write(kPatternStartStop, oneByte(SequenceAction::kStop));
  } catch (const Error&) {
    // The error that brought us here is the one to report; the device may be gone.
  }
}

void Dlpc350Projector::write(const Command& command, std::span<const std::uint8_t> payload) {
  exchange(false, command, payload);
}

std::vector<std::uint8_t> Dlpc350Projector::read(const Command& command) {
  Reply reply = exchange(true, command, {});
  if (reply.data.empty())
    throw Error(id() + ": " + commandText(command) +
                ": the DLPC350 answered the read with no data");
  return std::move(reply.data);
}

Reply Dlpc350Projector::exchange(bool read, const Command& command,
                                 std::span<const std::uint8_t> payload) {
  const std::string what = commandText(command);
  const std::uint8_t sequence = sequence_++;
  for (const Report& report : frameMessage(read, sequence, command, payload))
    usb_.write(report, what);
  const Reply reply = parseReply(usb_.read(what));
  if (reply.nack())
    throw Error(id() + ": the DLPC350 refused " + what + " (NACK: an unknown command or a bad " +
                "parameter)");
  if (reply.sequence != sequence)
    throw Error(id() + ": " + what + ": the answer has sequence byte " +
                std::to_string(reply.sequence) + ", not " + std::to_string(sequence) +
                " (an answer to another command)");
  return reply;
}

}  // namespace gridscan::drivers::dlpc350
