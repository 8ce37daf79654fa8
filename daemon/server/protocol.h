// The gridscand protocol's constants, shared by the server and the clients: its version, the error
// codes and the message limits. docs/protocol.md is the contract.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace gridscan::protocol {

inline constexpr int kVersion = 1;

// The error codes of {"error": {"code", "message"}}; docs/protocol.md says when each comes.
namespace code {
inline constexpr std::string_view kMalformed = "malformed";  // not one JSON object frame
inline constexpr std::string_view kTooLarge = "too_large";   // over server.max_request_bytes
inline constexpr std::string_view kVersion = "version";      // "protocol" missing or not ours
inline constexpr std::string_view kUnknownCommand = "unknown_command";
inline constexpr std::string_view kBadArgument = "bad_argument";  // a field missing or wrong
inline constexpr std::string_view kNotFound = "not_found";        // no patch of that id
inline constexpr std::string_view kBusy = "busy";                 // a scan is running
inline constexpr std::string_view kNotScanning = "not_scanning";  // cancel with no scan
inline constexpr std::string_view kInternal = "internal";  // the daemon failed (it keeps serving)
}  // namespace code

// Stream topics: the first frame of every stream message.
inline constexpr std::string_view kPatchTopic = "patch";
inline constexpr std::string_view kEventTopic = "event";

// A request is refused before it is read beyond this much over server.max_request_bytes: ZeroMQ
// drops the connection of a peer whose message exceeds it (no reply), which bounds memory.
inline constexpr std::size_t kHardRequestSlack = 1 << 20;

// What a request handler throws to answer with an error.
class Failure : public std::runtime_error {
 public:
  Failure(std::string_view code, const std::string& message)
      : std::runtime_error(message), code_(code) {}
  std::string_view code() const { return code_; }

 private:
  std::string_view code_;
};

}  // namespace gridscan::protocol
