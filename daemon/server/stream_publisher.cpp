#include "daemon/server/stream_publisher.h"

#include "daemon/server/protocol.h"
#include "daemon/server/socket_binding.h"

namespace gridscan::daemon {

StreamPublisher::StreamPublisher(zmq::context_t& context, const std::vector<std::string>& endpoints,
                                 const std::string& curve_secret_key)
    : socket_(context, zmq::socket_type::pub) {
  socket_.set(zmq::sockopt::sndhwm, kHighWaterMark);
  socket_.set(zmq::sockopt::linger, 0);
  endpoints_ = bindAll(socket_, endpoints, "stream", curve_secret_key);
}

void StreamPublisher::publishPatch(const EncodedPatch& patch) {
  std::lock_guard lock(mutex_);
  // PUB never blocks: at the high-water mark ZeroMQ drops the message for that subscriber.
  socket_.send(zmq::buffer(protocol::kPatchTopic), zmq::send_flags::sndmore);
  socket_.send(zmq::buffer(patch.header),
               patch.channels.empty() ? zmq::send_flags::none : zmq::send_flags::sndmore);
  for (std::size_t i = 0; i < patch.channels.size(); ++i)
    socket_.send(zmq::buffer(patch.channels[i]),
                 i + 1 < patch.channels.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  ++sent_;
}

void StreamPublisher::publishEvent(nlohmann::json event) {
  event["protocol"] = protocol::kVersion;
  const std::string text = event.dump();
  std::lock_guard lock(mutex_);
  socket_.send(zmq::buffer(protocol::kEventTopic), zmq::send_flags::sndmore);
  socket_.send(zmq::buffer(text), zmq::send_flags::none);
  ++sent_;
}

std::uint64_t StreamPublisher::sent() const {
  std::lock_guard lock(mutex_);
  return sent_;
}

}  // namespace gridscan::daemon
