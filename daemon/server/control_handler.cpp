#include "daemon/server/control_handler.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "daemon/server/protocol.h"
#include "pipeline/core/error.h"

namespace gridscan::daemon {
namespace {

using nlohmann::json;
using protocol::Failure;
namespace code = protocol::code;

const std::vector<std::string> kCommands = {"status", "devices",    "scan",   "cancel", "list",
                                            "get",    "get_frames", "delete", "config"};
const std::vector<std::string> kChannels = {"depth", "confidence", "texture"};

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

json errorJson(std::string_view error_code, const std::string& message) {
  return {{"protocol", protocol::kVersion},
          {"error", {{"code", std::string(error_code)}, {"message", message}}}};
}

// Every field of `request` must be one `command` takes.
void checkFields(const json& request, const std::string& command,
                 const std::vector<std::string>& fields) {
  for (const auto& [key, value] : request.items()) {
    if (key == "protocol" || key == "command") continue;
    if (std::find(fields.begin(), fields.end(), key) == fields.end())
      throw Failure(
          code::kBadArgument,
          command + ": unknown field '" + key + "'" +
              (fields.empty() ? " (it takes none)" : " (it takes: " + joined(fields) + ")"));
  }
}

std::uint64_t idField(const json& request, const std::string& command, const char* field) {
  if (!request.contains(field))
    throw Failure(code::kBadArgument, command + ": needs '" + field + "', a patch id");
  const json& id = request[field];
  if (!id.is_number_unsigned())
    throw Failure(
        code::kBadArgument,
        command + ": '" + field + "' must be a patch id (an integer >= 0), not " + id.dump());
  return id.get<std::uint64_t>();
}

std::optional<std::int64_t> integerField(const json& request, const std::string& command,
                                         const char* field, std::int64_t lo, std::int64_t hi) {
  if (!request.contains(field)) return std::nullopt;
  const json& v = request[field];
  if (!v.is_number_integer() || v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi)
    throw Failure(code::kBadArgument, command + ": '" + field + "' must be an integer in " +
                                          std::to_string(lo) + ".." + std::to_string(hi) +
                                          ", not " + v.dump());
  return v.get<std::int64_t>();
}

std::optional<double> numberField(const json& request, const std::string& command,
                                  const char* field, double lo, double hi) {
  if (!request.contains(field)) return std::nullopt;
  const json& v = request[field];
  if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi))
    throw Failure(code::kBadArgument, command + ": '" + field + "' must be a number in " +
                                          json(lo).dump() + ".." + json(hi).dump() + ", not " +
                                          v.dump());
  return v.get<double>();
}

std::optional<bool> boolField(const json& request, const std::string& command, const char* field) {
  if (!request.contains(field)) return std::nullopt;
  const json& v = request[field];
  if (!v.is_boolean())
    throw Failure(code::kBadArgument,
                  command + ": '" + field + "' must be true or false, not " + v.dump());
  return v.get<bool>();
}

std::optional<PatternSequence> sequenceField(const json& request, const std::string& command,
                                             const char* field) {
  if (!request.contains(field)) return std::nullopt;
  const json& v = request[field];
  if (!v.is_string())
    throw Failure(code::kBadArgument, command + ": '" + field +
                                          "' must be a pattern sequence's text (as devices "
                                          "reports its pattern), not " +
                                          v.dump());
  try {
    return PatternSequence::parse(v.get<std::string>());
  } catch (const Error& e) {
    throw Failure(code::kBadArgument, command + ": '" + field + "': " + e.what());
  }
}

struct GetOptions {
  bool u16 = false;
  std::vector<std::string> channels;  // empty: as stored
};

GetOptions getOptions(const json& request) {
  GetOptions options;
  if (request.contains("depth")) {
    const json& d = request["depth"];
    if (d == "u16")
      options.u16 = true;
    else if (d != "f32")
      throw Failure(code::kBadArgument, "get: 'depth' must be \"f32\" or \"u16\", not " + d.dump());
  }
  if (request.contains("channels")) {
    const json& c = request["channels"];
    if (!c.is_array())
      throw Failure(code::kBadArgument, "get: 'channels' must be an array of channel names");
    for (const json& name : c) {
      if (!name.is_string() ||
          std::find(kChannels.begin(), kChannels.end(), name.get<std::string>()) == kChannels.end())
        throw Failure(code::kBadArgument,
                      "get: channel " + name.dump() + " is not one of " + joined(kChannels));
      options.channels.push_back(name.get<std::string>());
    }
    if (std::find(options.channels.begin(), options.channels.end(), "depth") ==
        options.channels.end())
      throw Failure(code::kBadArgument, "get: 'channels' must include \"depth\"");
  }
  return options;
}

bool wants(const GetOptions& options, const std::string& channel) {
  return options.channels.empty() || std::find(options.channels.begin(), options.channels.end(),
                                               channel) != options.channels.end();
}

}  // namespace

json patchJson(const StoredPatch& p) {
  return {{"id", p.id},
          {"scan_id", p.metadata.scan_id},
          {"view", p.metadata.view},
          {"timestamp_ns", p.metadata.timestamp_ns},
          {"exposure_us", p.metadata.exposure_us},
          {"pattern", p.metadata.pattern},
          {"width", p.width},
          {"height", p.height},
          {"valid_count", p.valid_count},
          {"channels", p.channels},
          {"bytes", p.bytes},
          {"frame_set", p.frame_set},
          {"frame_set_bytes", p.frame_set_bytes}};
}

ControlHandler::ControlHandler(Scanner& scanner, PatchStore& store, std::string config_json,
                               std::size_t max_request_bytes)
    : scanner_(scanner),
      store_(store),
      config_json_(std::move(config_json)),
      max_request_bytes_(max_request_bytes) {}

Reply ControlHandler::handle(const std::vector<std::string>& frames) const {
  Reply reply;
  json answer;
  try {
    if (frames.size() != 1)
      throw Failure(code::kMalformed,
                    "a request is one frame, this one has " + std::to_string(frames.size()));
    if (frames[0].size() > max_request_bytes_)
      throw Failure(code::kTooLarge, "the request has " + std::to_string(frames[0].size()) +
                                         " bytes, more than the " +
                                         std::to_string(max_request_bytes_) +
                                         " this daemon takes (server.max_request_bytes)");
    json request;
    try {
      request = json::parse(frames[0]);
    } catch (const json::parse_error& e) {
      throw Failure(code::kMalformed, std::string("the request is not JSON: ") + e.what());
    }
    if (!request.is_object()) throw Failure(code::kMalformed, "the request is not a JSON object");
    if (!request.contains("protocol") || request["protocol"] != protocol::kVersion)
      throw Failure(code::kVersion,
                    "the request must say \"protocol\": " + std::to_string(protocol::kVersion) +
                        " (it says " +
                        (request.contains("protocol") ? request["protocol"].dump() : "nothing") +
                        ")");
    answer = run(request, reply);
    answer["protocol"] = protocol::kVersion;
  } catch (const Failure& f) {
    answer = errorJson(f.code(), f.what());
    reply.frames.clear();
  } catch (const Error& e) {
    answer = errorJson(code::kInternal, e.what());
    reply.frames.clear();
  } catch (const std::exception& e) {
    answer = errorJson(code::kInternal, std::string("unexpected failure: ") + e.what());
    reply.frames.clear();
  }
  reply.json = answer.dump();
  return reply;
}

json ControlHandler::run(const json& request, Reply& reply) const {
  if (!request.contains("command") || !request["command"].is_string())
    throw Failure(code::kBadArgument,
                  "the request needs \"command\", a string (one of " + joined(kCommands) + ")");
  const std::string command = request["command"];
  if (command == "status") {
    checkFields(request, command, {});
    return {{"status", scanner_.status()}};
  }
  if (command == "devices") {
    checkFields(request, command, {});
    return {{"devices", scanner_.devices()}};
  }
  if (command == "config") {
    checkFields(request, command, {});
    return {{"config", json::parse(config_json_)}};
  }
  if (command == "scan") {
    checkFields(request, command, {"views", "exposure_us", "record", "sequence", "start_deg"});
    ScanRequest scan;
    if (auto views = integerField(request, command, "views", 1, 360)) scan.views = int(*views);
    scan.exposure_us = numberField(request, command, "exposure_us", 1, 10e6);
    scan.record = boolField(request, command, "record").value_or(false);
    scan.sequence = sequenceField(request, command, "sequence");
    scan.start_deg = numberField(request, command, "start_deg", 0, 360).value_or(0);
    if (scan.start_deg == 360)
      throw Failure(code::kBadArgument, "scan: 'start_deg' must be below 360, not 360 (use 0)");
    return {{"scan_id", scanner_.startScan(scan)}};
  }
  if (command == "cancel") {
    checkFields(request, command, {});
    return {{"scan_id", scanner_.cancelScan()}};
  }
  if (command == "list") {
    checkFields(request, command, {"scan_id"});
    const auto scan = integerField(request, command, "scan_id", 0, INT64_MAX);
    json patches = json::array();
    for (const StoredPatch& p : store_.list())
      if (!scan || p.metadata.scan_id == std::uint64_t(*scan)) patches.push_back(patchJson(p));
    return {{"patches", patches}};
  }
  if (command == "delete") {
    checkFields(request, command, {"id"});
    const std::uint64_t id = idField(request, command, "id");
    if (!store_.remove(id))
      throw Failure(code::kNotFound, "delete: no patch " + std::to_string(id) + " in the store");
    return {{"deleted", id}};
  }
  if (command == "get") {
    checkFields(request, command, {"id", "depth", "channels"});
    const std::uint64_t id = idField(request, command, "id");
    const GetOptions options = getOptions(request);
    const std::optional<StoredPatch> entry = store_.find(id);
    std::optional<EncodedPatch> encoded;
    if (entry) {
      // Sent as stored unless the request asks for less or for another depth encoding.
      const bool as_stored =
          !options.u16 && std::all_of(entry->channels.begin(), entry->channels.end(),
                                      [&](const std::string& c) { return wants(options, c); });
      if (as_stored) {
        encoded = store_.readEncoded(id);
      } else if (std::optional<DepthPatch> patch = store_.read(id)) {
        if (!wants(options, "confidence")) patch->clearConfidence();
        if (!wants(options, "texture")) patch->clearTexture();
        GspOptions gsp;
        if (options.u16) gsp.depth = GspOptions::Depth::U16;
        encoded = encodePatch(*patch, gsp);
      }
    }
    if (!entry || !encoded)
      throw Failure(code::kNotFound, "get: no patch " + std::to_string(id) + " in the store");
    reply.frames.push_back(std::move(encoded->header));
    for (std::vector<std::uint8_t>& c : encoded->channels)
      reply.frames.emplace_back(c.begin(), c.end());
    return {{"patch", patchJson(*entry)}};
  }
  if (command == "get_frames") {
    checkFields(request, command, {"id"});
    const std::uint64_t id = idField(request, command, "id");
    const std::optional<StoredPatch> entry = store_.find(id);
    if (entry && !entry->frame_set)
      throw Failure(code::kNotFound, "get_frames: patch " + std::to_string(id) +
                                         " has no frame set (its scan did not record)");
    std::optional<std::vector<StoredFile>> files;
    if (entry) files = store_.readFrameSetFiles(id);
    if (!files)  // unknown, or removed since
      throw Failure(code::kNotFound,
                    "get_frames: no patch " + std::to_string(id) + " in the store");
    json names = json::array();
    for (StoredFile& f : *files) {
      names.push_back(f.name);
      reply.frames.push_back(std::move(f.bytes));
    }
    return {{"patch", patchJson(*entry)}, {"files", names}};
  }
  throw Failure(code::kUnknownCommand,
                "unknown command '" + command + "' (the commands are: " + joined(kCommands) + ")");
}

}  // namespace gridscan::daemon
