// The C++ client of gridscand (docs/protocol.md): Client speaks to the control socket (REQ), one
// request at a time; Subscriber reads the stream socket (SUB). The `gridscan` CLI is built on it.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>
#include <zmq.hpp>

#include "pipeline/core/depth_patch.h"
#include "pipeline/core/error.h"

namespace gridscan::client {

// The daemon answered with {"error": {"code", "message"}}.
class ProtocolError : public Error {
 public:
  ProtocolError(std::string code, const std::string& message)
      : Error(message + " [" + code + "]"), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

struct GetOptions {
  bool u16 = false;                   // depth in the compact 16-bit encoding
  std::vector<std::string> channels;  // empty: every stored channel
};

class Client {
 public:
  static constexpr std::chrono::milliseconds kDefaultTimeout{30000};

  // Connects lazily; a request with no reply within `timeout` throws Error naming the endpoint.
  explicit Client(std::string endpoint, std::chrono::milliseconds timeout = kDefaultTimeout);
  ~Client();

  // One request (gets "protocol" added), its reply's JSON; ProtocolError for an error reply.
  nlohmann::json request(nlohmann::json request);
  // The raw exchange: frames out, frames back, nothing checked (for tests of bad requests).
  std::vector<std::string> exchange(const std::vector<std::string>& frames);

  nlohmann::json status();
  nlohmann::json devices();
  // The new scan's id.
  std::uint64_t scan(std::optional<int> views = std::nullopt,
                     std::optional<double> exposure_us = std::nullopt);
  std::uint64_t cancel();
  // The stored patches (list's entries), of one scan or all.
  std::vector<nlohmann::json> list(std::optional<std::uint64_t> scan_id = std::nullopt);
  // A stored patch, every checksum checked.
  DepthPatch get(std::uint64_t id, const GetOptions& options = {});
  void remove(std::uint64_t id);

  const std::string& endpoint() const { return endpoint_; }

 private:
  zmq::socket_t& socket();

  std::string endpoint_;
  std::chrono::milliseconds timeout_;
  zmq::context_t context_;
  std::unique_ptr<zmq::socket_t> socket_;
  std::vector<std::string> last_frames_;  // the last reply, for get's payload frames
};

// A stream message: an event's JSON, or a new patch.
using StreamMessage = std::variant<nlohmann::json, DepthPatch>;

class Subscriber {
 public:
  // Subscribes to patches and events, or to events only.
  explicit Subscriber(const std::string& endpoint, bool patches = true);

  // The next message, or std::nullopt when none came within `timeout`. Throws Error for a message
  // that is not the protocol's.
  std::optional<StreamMessage> next(std::chrono::milliseconds timeout);

 private:
  std::string endpoint_;
  zmq::context_t context_;
  zmq::socket_t socket_;
};

// The stream endpoint of a daemon, from its status, on the transport of `control_endpoint` (ipc
// with ipc, tcp with tcp).
std::string streamEndpointFor(const nlohmann::json& status, const std::string& control_endpoint);

}  // namespace gridscan::client
