#include "clients/client/client.h"

#include <span>
#include <utility>

#include "daemon/server/protocol.h"
#include "pipeline/io/gsp_format.h"

namespace gridscan::client {
namespace {

using nlohmann::json;

std::vector<std::string> receiveAll(zmq::socket_t& socket) {
  std::vector<std::string> frames;
  zmq::message_t frame;
  do {
    if (!socket.recv(frame)) break;
    frames.emplace_back(frame.to_string());
  } while (frame.more());
  return frames;
}

void sendAll(zmq::socket_t& socket, const std::vector<std::string>& frames) {
  for (std::size_t i = 0; i < frames.size(); ++i)
    socket.send(zmq::buffer(frames[i]),
                i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
}

DepthPatch decodeFrames(const std::vector<std::string>& frames, std::size_t first,
                        std::string_view what) {
  if (frames.size() <= first) throw Error(std::string(what) + ": no .gsp header frame");
  std::vector<std::span<const std::uint8_t>> channels;
  for (std::size_t i = first + 1; i < frames.size(); ++i)
    channels.emplace_back(reinterpret_cast<const std::uint8_t*>(frames[i].data()),
                          frames[i].size());
  return decodePatch(frames[first], channels, what);
}

json parseJson(const std::string& text, const std::string& what) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error(what + ": not JSON: " + e.what());
  }
}

}  // namespace

Client::Client(std::string endpoint, std::chrono::milliseconds timeout)
    : endpoint_(std::move(endpoint)), timeout_(timeout) {}

Client::~Client() = default;

zmq::socket_t& Client::socket() {
  if (!socket_) {
    socket_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::req);
    socket_->set(zmq::sockopt::linger, 0);
    socket_->set(zmq::sockopt::rcvtimeo, int(timeout_.count()));
    try {
      socket_->connect(endpoint_);
    } catch (const zmq::error_t& e) {
      socket_.reset();
      throw Error(endpoint_ + ": cannot connect: " + e.what());
    }
  }
  return *socket_;
}

std::vector<std::string> Client::exchange(const std::vector<std::string>& frames) {
  zmq::socket_t& s = socket();
  sendAll(s, frames);
  std::vector<std::string> reply = receiveAll(s);
  if (reply.empty()) {
    // A REQ socket that missed its reply cannot send again; the next request gets a new one.
    socket_.reset();
    throw Error(endpoint_ + ": no reply within " + std::to_string(timeout_.count()) +
                " ms (is gridscand running there?)");
  }
  return reply;
}

json Client::request(json request) {
  request["protocol"] = protocol::kVersion;
  last_frames_.clear();
  last_frames_ = exchange({request.dump()});
  const json reply = parseJson(last_frames_.front(), endpoint_ + ": reply");
  if (reply.contains("error"))
    throw ProtocolError(reply["error"].value("code", "?"), reply["error"].value("message", "?"));
  return reply;
}

json Client::status() {
  return request({{"command", "status"}})["status"];
}

json Client::devices() {
  return request({{"command", "devices"}})["devices"];
}

std::uint64_t Client::scan(std::optional<int> views, std::optional<double> exposure_us) {
  json r = {{"command", "scan"}};
  if (views) r["views"] = *views;
  if (exposure_us) r["exposure_us"] = *exposure_us;
  return request(r)["scan_id"];
}

std::uint64_t Client::cancel() {
  return request({{"command", "cancel"}})["scan_id"];
}

std::vector<json> Client::list(std::optional<std::uint64_t> scan_id) {
  json r = {{"command", "list"}};
  if (scan_id) r["scan_id"] = *scan_id;
  return request(r)["patches"];
}

DepthPatch Client::get(std::uint64_t id, const GetOptions& options) {
  json r = {{"command", "get"}, {"id", id}, {"depth", options.u16 ? "u16" : "f32"}};
  if (!options.channels.empty()) r["channels"] = options.channels;
  request(r);
  return decodeFrames(last_frames_, 1, endpoint_ + ": patch " + std::to_string(id));
}

void Client::remove(std::uint64_t id) {
  request({{"command", "delete"}, {"id", id}});
}

Subscriber::Subscriber(const std::string& endpoint, bool patches)
    : endpoint_(endpoint), socket_(context_, zmq::socket_type::sub) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.set(zmq::sockopt::subscribe, std::string(protocol::kEventTopic));
  if (patches) socket_.set(zmq::sockopt::subscribe, std::string(protocol::kPatchTopic));
  try {
    socket_.connect(endpoint);
  } catch (const zmq::error_t& e) {
    throw Error(endpoint + ": cannot connect: " + e.what());
  }
}

std::optional<StreamMessage> Subscriber::next(std::chrono::milliseconds timeout) {
  zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
  zmq::poll(&item, 1, timeout);
  if (!(item.revents & ZMQ_POLLIN)) return std::nullopt;
  const std::vector<std::string> frames = receiveAll(socket_);
  const std::string what = endpoint_ + ": stream message";
  if (frames.size() == 2 && frames[0] == protocol::kEventTopic)
    return StreamMessage(parseJson(frames[1], what));
  if (frames.size() >= 2 && frames[0] == protocol::kPatchTopic)
    return StreamMessage(decodeFrames(frames, 1, what));
  throw Error(what + ": neither an event nor a patch (" + std::to_string(frames.size()) +
              " frames)");
}

std::string streamEndpointFor(const json& status, const std::string& control_endpoint) {
  const std::string transport = control_endpoint.substr(0, control_endpoint.find("://"));
  for (const json& e : status["endpoints"]["stream"])
    if (e.get<std::string>().starts_with(transport + "://")) return e;
  throw Error(control_endpoint + ": the daemon has no " + transport + " stream endpoint");
}

}  // namespace gridscan::client
