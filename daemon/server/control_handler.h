// ControlHandler: one control request in, one reply out, with no socket in sight: it parses and
// checks the JSON, runs the command against the scanner and the store, and turns every failure
// into {"error": {"code", "message"}}. docs/protocol.md is the contract it implements.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "daemon/store/patch_store.h"
#include "pipeline/patterns/pattern_sequence.h"

namespace gridscan::daemon {

// A scan as a request asks for it; unset fields take the config's.
struct ScanRequest {
  std::optional<int> views;
  std::optional<double> exposure_us;
  bool record = false;  // keep each view's frame set in the store with its patch
  std::optional<PatternSequence> sequence;  // parsed; the Scanner checks it fits the rig
  // The stage's position for view 0, degrees in [0, 360); view k at start_deg + k * 360 / views.
  double start_deg = 0;
};

// What runs scans, as the control socket sees it. Calls come from the server's thread.
class Scanner {
 public:
  virtual ~Scanner() = default;
  virtual nlohmann::json status() const = 0;
  virtual nlohmann::json devices() const = 0;
  // The new scan's id; protocol::Failure (busy, bad_argument: also a sequence the rig cannot run)
  // when it cannot start.
  virtual std::uint64_t startScan(const ScanRequest& request) = 0;
  // The cancelled scan's id; protocol::Failure (not_scanning) with none running.
  virtual std::uint64_t cancelScan() = 0;
};

// A reply: the JSON frame, then for `get` the .gsp header and payload frames, for `get_frames`
// the frame set's files.
struct Reply {
  std::string json;
  std::vector<std::string> frames;
};

class ControlHandler {
 public:
  // All borrowed. `config_json` is the config command's answer.
  ControlHandler(Scanner& scanner, PatchStore& store, std::string config_json,
                 std::size_t max_request_bytes);

  // `frames` is one request as received (a request is exactly one frame).
  Reply handle(const std::vector<std::string>& frames) const;

 private:
  nlohmann::json run(const nlohmann::json& request, Reply& reply) const;

  Scanner& scanner_;
  PatchStore& store_;
  std::string config_json_;
  std::size_t max_request_bytes_;
};

// A stored patch as list and get describe it.
nlohmann::json patchJson(const StoredPatch& patch);

}  // namespace gridscan::daemon
