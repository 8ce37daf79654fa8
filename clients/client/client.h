// The C++ client of gridscand (docs/protocol.md): Client speaks to the control socket (REQ), one
// request at a time; Subscriber reads the stream socket (SUB). The `gridscan` CLI is built on it.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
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
#include "pipeline/decode/frame_set.h"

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

// What a client needs to reach gridscand's tcp:// endpoints over CURVE (docs/protocol.md, "CURVE"):
// the daemon's public key and the client's key pair, Z85.
struct CurveKeys {
  std::string server_public;
  std::string client_public;
  std::string client_secret;
};

// From key files in the daemon's format (docs/config.md): a file holding the daemon's public key,
// and one holding the client's secret key, as the daemon's curve_secret_key holds its own; the
// client's public key is derived from it. gridscan::Error naming the file and what is wrong.
CurveKeys loadCurveKeys(const std::filesystem::path& server_public_file,
                        const std::filesystem::path& client_secret_file);

// A scan as `scan` asks for it (docs/protocol.md); unset fields take the daemon's config.
struct ScanOptions {
  std::optional<int> views = std::nullopt;
  std::optional<double> exposure_us = std::nullopt;
  bool record = false;  // the daemon keeps each view's frame set with its patch
  // A pattern sequence's text for this scan instead of the daemon's (devices' "pattern").
  std::optional<std::string> sequence = std::nullopt;
  // The stage's position for view 0, degrees; unset: 0.
  std::optional<double> start_deg = std::nullopt;
};

class Client {
 public:
  static constexpr std::chrono::milliseconds kDefaultTimeout{30000};

  // Connects lazily; a request with no reply within `timeout` throws Error naming the endpoint.
  // With `curve`, the connection speaks CURVE; it needs a tcp:// endpoint, since gridscand serves
  // ipc:// without it. A handshake the daemon refuses (CURVE keys it does not admit, or none where
  // it wants them) throws Error saying so as soon as ZeroMQ reports it, without waiting out
  // `timeout`.
  explicit Client(std::string endpoint, std::chrono::milliseconds timeout = kDefaultTimeout,
                  std::optional<CurveKeys> curve = std::nullopt);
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
  std::uint64_t scan(const ScanOptions& options);
  std::uint64_t cancel();
  // The stored patches (list's entries), of one scan or all.
  std::vector<nlohmann::json> list(std::optional<std::uint64_t> scan_id = std::nullopt);
  // A stored patch, every checksum checked.
  DepthPatch get(std::uint64_t id, const GetOptions& options = {});
  // The frame set a recorded patch was decoded from, every file checked as readFrameSet checks a
  // directory (pipeline/io/frame_set_file.h); ProtocolError not_found for a patch without one.
  FrameSet getFrames(std::uint64_t id);
  void remove(std::uint64_t id);

  const std::string& endpoint() const { return endpoint_; }

 private:
  zmq::socket_t& socket();

  // The handshake failure the monitor reported, if any, in words.
  std::optional<std::string> refusal();

  std::string endpoint_;
  std::chrono::milliseconds timeout_;
  std::optional<CurveKeys> curve_;
  zmq::context_t context_;
  std::unique_ptr<zmq::socket_t> socket_;
  std::unique_ptr<zmq::socket_t> monitor_;  // socket_'s handshake failures
  std::vector<std::string> last_frames_;    // the last reply, for get's payload frames
};

// A stream message: an event's JSON, or a new patch.
using StreamMessage = std::variant<nlohmann::json, DepthPatch>;

class Subscriber {
 public:
  // Subscribes to patches and events, or to events only; over CURVE with `curve` (a tcp://
  // endpoint only). A SUB socket the daemon refuses just receives nothing.
  explicit Subscriber(const std::string& endpoint, bool patches = true,
                      const std::optional<CurveKeys>& curve = std::nullopt);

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
