#include "clients/client/client.h"

#include <zmq.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <map>
#include <span>
#include <utility>

#include "daemon/config/curve_key_file.h"
#include "daemon/server/protocol.h"
#include "pipeline/io/frame_set_file.h"
#include "pipeline/io/gsp_format.h"

namespace gridscan::client {
namespace {

using nlohmann::json;

// Every frame of the next message, as ZeroMQ received them.
std::vector<zmq::message_t> receiveMessages(zmq::socket_t& socket) {
  std::vector<zmq::message_t> frames;
  for (bool more = true; more;) {
    zmq::message_t frame;
    if (!socket.recv(frame)) break;
    more = frame.more();
    frames.push_back(std::move(frame));
  }
  return frames;
}

std::vector<std::string> receiveAll(zmq::socket_t& socket) {
  std::vector<std::string> frames;
  for (const zmq::message_t& frame : receiveMessages(socket))
    frames.emplace_back(frame.to_string());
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

void checkCurveEndpoint(const std::string& endpoint) {
  if (!endpoint.starts_with("tcp://"))
    throw Error(endpoint + ": CURVE keys are for tcp:// endpoints; gridscand serves " +
                endpoint.substr(0, endpoint.find("://")) + ":// without CURVE");
}

// CURVE's three socket options, set before connect.
void setCurve(zmq::socket_t& socket, const std::string& endpoint, const CurveKeys& keys) {
  checkCurveEndpoint(endpoint);
  socket.set(zmq::sockopt::curve_serverkey, keys.server_public);
  socket.set(zmq::sockopt::curve_publickey, keys.client_public);
  socket.set(zmq::sockopt::curve_secretkey, keys.client_secret);
}

// A monitor endpoint of this process's own: each client socket gets one.
std::string monitorEndpoint() {
  static std::atomic<unsigned> next{0};
  return "inproc://gridscan-client-monitor-" + std::to_string(next++);
}

// A handshake failure event in words, for the message saying why the daemon refused.
std::string handshakeFailure(std::uint16_t event, std::uint32_t value, bool curve) {
  constexpr const char* kGiveKeys = "give it the daemon's public key and a client key pair";
  if (event == ZMQ_EVENT_HANDSHAKE_FAILED_AUTH)
    return "the daemon refused this client's CURVE key (status " + std::to_string(value) +
           "): its public key is not in the daemon's server.curve_client_keys";
  const bool mismatch = event == ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL &&
                        value == ZMQ_PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH;
  if (mismatch && curve) return "the daemon does not speak CURVE there, and this client does";
  if (mismatch)
    return std::string("the daemon speaks CURVE there and this client does not: ") + kGiveKeys;
  char detail[64];
  std::snprintf(detail, sizeof detail, "ZeroMQ handshake event 0x%x, 0x%x", unsigned(event),
                unsigned(value));
  if (curve)
    return "the CURVE handshake failed (" + std::string(detail) +
           "; is the daemon's public key the right one?)";
  // A daemon that serves CURVE may close the connection before this client has read its
  // greeting, so the mismatch shows as a failed write (EPIPE) instead.
  return "the daemon ended the connection in the handshake (" + std::string(detail) +
         "), as one serving CURVE does to a client without keys: " + kGiveKeys;
}

json parseJson(const std::string& text, const std::string& what) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error(what + ": not JSON: " + e.what());
  }
}

}  // namespace

CurveKeys loadCurveKeys(const std::filesystem::path& server_public_file,
                        const std::filesystem::path& client_secret_file) {
  if (!zmq_has("curve")) throw Error("this libzmq was built without CURVE");
  CurveKeys keys;
  keys.server_public = daemon::readOneCurveKey(server_public_file, "a public key file");
  keys.client_secret = daemon::readOneCurveKey(client_secret_file, "a secret key file");
  char client_public[41];
  if (zmq_curve_public(client_public, keys.client_secret.c_str()) != 0)
    throw Error(client_secret_file.string() +
                ": cannot derive the public key: " + zmq_strerror(zmq_errno()));
  keys.client_public = client_public;
  if (keys.client_public == keys.server_public)
    throw Error(client_secret_file.string() + ": the secret key of " + server_public_file.string() +
                "'s public key, not a client's");
  return keys;
}

Client::Client(std::string endpoint, std::chrono::milliseconds timeout,
               std::optional<CurveKeys> curve)
    : endpoint_(std::move(endpoint)), timeout_(timeout), curve_(std::move(curve)) {
  if (curve_) checkCurveEndpoint(endpoint_);
}

Client::~Client() = default;

zmq::socket_t& Client::socket() {
  if (!socket_) {
    socket_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::req);
    socket_->set(zmq::sockopt::linger, 0);
    if (curve_) setCurve(*socket_, endpoint_, *curve_);
    // Before connect, so that the first handshake's failure is seen.
    const std::string monitor = monitorEndpoint();
    if (zmq_socket_monitor(socket_->handle(), monitor.c_str(),
                           ZMQ_EVENT_HANDSHAKE_FAILED_NO_DETAIL |
                               ZMQ_EVENT_HANDSHAKE_FAILED_PROTOCOL |
                               ZMQ_EVENT_HANDSHAKE_FAILED_AUTH) != 0)
      throw Error(endpoint_ + ": cannot monitor the connection: " + zmq_strerror(zmq_errno()));
    monitor_ = std::make_unique<zmq::socket_t>(context_, zmq::socket_type::pair);
    monitor_->set(zmq::sockopt::linger, 0);
    monitor_->connect(monitor);
    try {
      socket_->connect(endpoint_);
    } catch (const zmq::error_t& e) {
      monitor_.reset();
      socket_.reset();
      throw Error(endpoint_ + ": cannot connect: " + e.what());
    }
  }
  return *socket_;
}

std::optional<std::string> Client::refusal() {
  // An event: [2-byte event id, 4-byte value], then the endpoint (docs: zmq_socket_monitor).
  const std::vector<std::string> event = receiveAll(*monitor_);
  if (event.empty() || event[0].size() != 6) return std::nullopt;
  std::uint16_t id = 0;
  std::uint32_t value = 0;
  std::memcpy(&id, event[0].data(), sizeof id);
  std::memcpy(&value, event[0].data() + 2, sizeof value);
  return handshakeFailure(id, value, curve_.has_value());
}

std::vector<std::string> Client::exchange(const std::vector<std::string>& frames) {
  zmq::socket_t& s = socket();
  sendAll(s, frames);
  // The reply, a refused handshake or the timeout, whichever comes first.
  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  std::optional<std::string> refused;
  bool replied = false;
  while (!replied && !refused) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    zmq::pollitem_t items[] = {{s.handle(), 0, ZMQ_POLLIN, 0},
                               {monitor_->handle(), 0, ZMQ_POLLIN, 0}};
    zmq::poll(items, 2, left);
    replied = items[0].revents & ZMQ_POLLIN;
    if (!replied && (items[1].revents & ZMQ_POLLIN)) refused = refusal();
  }
  if (replied) return receiveAll(s);
  // A REQ socket that missed its reply cannot send again; the next request gets a new one.
  monitor_.reset();
  socket_.reset();
  if (refused) throw Error(endpoint_ + ": refused in the handshake: " + *refused);
  throw Error(endpoint_ + ": no reply within " + std::to_string(timeout_.count()) +
              " ms (is gridscand running there?)");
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
  return scan(ScanOptions{.views = views, .exposure_us = exposure_us});
}

std::uint64_t Client::scan(const ScanOptions& options) {
  json r = {{"command", "scan"}};
  if (options.views) r["views"] = *options.views;
  if (options.exposure_us) r["exposure_us"] = *options.exposure_us;
  if (options.record) r["record"] = true;
  if (options.sequence) r["sequence"] = *options.sequence;
  if (options.start_deg) r["start_deg"] = *options.start_deg;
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

FrameSet Client::getFrames(std::uint64_t id) {
  const json reply = request({{"command", "get_frames"}, {"id", id}});
  const std::string what = endpoint_ + " get_frames " + std::to_string(id);
  const json& names = reply["files"];
  if (!names.is_array() || names.size() + 1 != last_frames_.size())
    throw Error(what + ": the reply lists " + std::to_string(names.size()) + " files and has " +
                std::to_string(last_frames_.size() - 1) + " frames after its JSON");
  std::map<std::string, const std::string*> files;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!names[i].is_string()) throw Error(what + ": file " + names[i].dump() + " is no name");
    files.emplace(names[i].get<std::string>(), &last_frames_[i + 1]);
  }
  return readFrameSet(
      FrameSetFiles{what,
                    [&](const std::string& name, std::uint64_t max_bytes,
                        std::string_view kind) -> std::optional<std::string> {
                      const auto it = files.find(name);
                      if (it == files.end()) return std::nullopt;
                      if (it->second->size() > max_bytes)
                        throw Error(what + "/" + name + ": " + std::to_string(it->second->size()) +
                                    " bytes, more than the " + std::to_string(max_bytes) + " " +
                                    std::string(kind) + " may have");
                      return *it->second;
                    }});
}

void Client::remove(std::uint64_t id) {
  request({{"command", "delete"}, {"id", id}});
}

Subscriber::Subscriber(const std::string& endpoint, bool patches,
                       const std::optional<CurveKeys>& curve)
    : endpoint_(endpoint), socket_(context_, zmq::socket_type::sub) {
  socket_.set(zmq::sockopt::linger, 0);
  if (curve) setCurve(socket_, endpoint, *curve);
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
  // Decoded from ZeroMQ's buffers: a patch's 8-16 MB are not copied first.
  const std::vector<zmq::message_t> frames = receiveMessages(socket_);
  const std::string what = endpoint_ + ": stream message";
  const std::string_view topic = frames.empty() ? "" : frames[0].to_string_view();
  if (frames.size() == 2 && topic == protocol::kEventTopic)
    return StreamMessage(parseJson(frames[1].to_string(), what));
  if (frames.size() >= 2 && topic == protocol::kPatchTopic) {
    std::vector<std::span<const std::uint8_t>> channels;
    for (std::size_t i = 2; i < frames.size(); ++i)
      channels.emplace_back(frames[i].data<std::uint8_t>(), frames[i].size());
    return StreamMessage(decodePatch(frames[1].to_string_view(), channels, what));
  }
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
