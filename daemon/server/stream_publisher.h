// StreamPublisher: the stream socket (PUB). Each new patch goes out as [topic "patch", .gsp header,
// one frame per channel payload]; each event as [topic "event", JSON]. It never waits for a
// subscriber: a subscriber more than kHighWaterMark messages behind loses live messages (the
// store keeps every patch, for a client to fetch by id). Thread-safe: the acquisition's threads
// publish through one socket, under a lock.
#pragma once

#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>
#include <zmq.hpp>

#include "pipeline/io/gsp_format.h"

namespace gridscan::daemon {

class StreamPublisher {
 public:
  // Messages queued per subscriber before it loses live ones.
  static constexpr int kHighWaterMark = 16;

  // Binds the endpoints (gridscan::Error naming one that fails); `curve_secret_key`:
  // socket_binding.h.
  StreamPublisher(zmq::context_t& context, const std::vector<std::string>& endpoints,
                  const std::string& curve_secret_key = "");

  void publishPatch(const EncodedPatch& patch);
  // `event` gets "protocol" added.
  void publishEvent(nlohmann::json event);

  const std::vector<std::string>& endpoints() const { return endpoints_; }
  // Messages sent to the socket (ZeroMQ does not tell how many a slow subscriber lost).
  std::uint64_t sent() const;

 private:
  mutable std::mutex mutex_;
  zmq::socket_t socket_;
  std::vector<std::string> endpoints_;
  std::uint64_t sent_ = 0;
};

}  // namespace gridscan::daemon
