// gridscand: the acquisition service. It reads its config (or runs on the embedded default, the
// simulated rig), opens the store and the devices, binds the control and stream sockets, tells
// systemd READY=1 and serves until SIGTERM or SIGINT; then STOPPING=1, the view in hand is decoded
// and stored, and it exits 0.
#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <zmq.hpp>

#include "daemon/config/daemon_config.h"
#include "daemon/gridscand/notifier.h"
#include "daemon/gridscand/rig.h"
#include "daemon/gridscand/scan_engine.h"
#include "daemon/server/control_handler.h"
#include "daemon/server/control_server.h"
#include "daemon/server/curve_authenticator.h"
#include "daemon/server/stream_publisher.h"
#include "daemon/store/patch_store.h"
#include "pipeline/core/error.h"

namespace gridscan::daemon {
namespace {

// SIGTERM and SIGINT as a readable fd, blocked first so that every thread started later inherits
// the mask and none is interrupted by them.
int stopSignals() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  const int fd = signalfd(-1, &signals, SFD_CLOEXEC);
  if (fd < 0) throw Error("cannot make a signalfd for SIGTERM and SIGINT");
  return fd;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : " ") + i;
  return out;
}

int serve(const DaemonConfig& config) {
  const int stop_fd = stopSignals();
  Notifier notifier;
  notifier.status("opening the store and the devices");
  PatchStore store(config.store.directory,
                   {.max_bytes = config.store.max_bytes, .max_patches = config.store.max_patches});
  for (const std::string& problem : store.problems())
    std::fprintf(stderr, "gridscand: store: left alone, not listed: %s\n", problem.c_str());
  Rig rig = openRig(config);
  zmq::context_t context;
  // The ZAP handler is bound before any CURVE socket, so that no handshake goes unchecked.
  std::optional<CurveAuthenticator> curve;
  if (config.server.curve.enabled())
    curve.emplace(context, config.server.curve.client_keys,
                  std::vector<std::string>{"control", "stream"});
  const std::string& secret_key = config.server.curve.secret_key;
  StreamPublisher stream(context, config.server.stream, secret_key);
  ControlServer control(context, config.server.control, config.server.max_request_bytes,
                        secret_key);
  const nlohmann::json endpoints = {{"control", control.endpoints()},
                                    {"stream", stream.endpoints()}};
  ScanEngine engine(rig, store, stream, notifier, config.scan, config.server.stream_encoding,
                    config.store.zstd_level, endpoints);
  const ControlHandler handler(engine, store, configJson(config), config.server.max_request_bytes);
  std::fprintf(stderr,
               "gridscand: config %s; camera %s, projector %s, stage %s; store %s (%zu patches)\n"
               "gridscand: control on %s\ngridscand: stream on %s (%s channels)%s\n",
               config.source.c_str(), rig.camera->id().c_str(), rig.projector->id().c_str(),
               rig.stage ? rig.stage->id().c_str() : "none", store.directory().c_str(),
               store.count(), joined(control.endpoints()).c_str(),
               joined(stream.endpoints()).c_str(),
               config.server.stream_encoding == StreamEncoding::Raw ? "raw" : "zstd",
               curve ? ("\ngridscand: CURVE on tcp:// for " +
                        std::to_string(config.server.curve.client_keys.size()) + " client keys")
                           .c_str()
                     : "");
  notifier.ready("idle, " + std::to_string(store.count()) + " patches stored");
  control.serve(handler, stop_fd);
  notifier.stopping();
  std::fprintf(stderr, "gridscand: stopping\n");
  engine.stop();
  ::close(stop_fd);
  return 0;
}

}  // namespace
}  // namespace gridscan::daemon

int main(int argc, char** argv) {
  CLI::App app{"gridscand: the gridscan acquisition service (docs/config.md, docs/protocol.md)"};
  std::optional<std::string> config_path, check_path;
  bool print_default = false;
  app.add_option("--config", config_path, "The TOML config (default: the embedded simulated rig)");
  app.add_option("--check-config", check_path, "Validate a config file and exit");
  app.add_flag("--print-default-config", print_default, "Print the embedded default config");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (print_default) {
      std::fputs(std::string(gridscan::daemon::defaultConfigText()).c_str(), stdout);
      return 0;
    }
    if (check_path) {
      gridscan::daemon::loadConfig(*check_path);
      std::printf("%s: valid\n", check_path->c_str());
      return 0;
    }
    return gridscan::daemon::serve(config_path ? gridscan::daemon::loadConfig(*config_path)
                                               : gridscan::daemon::defaultConfig());
  } catch (const gridscan::Error& e) {
    std::fprintf(stderr, "gridscand: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gridscand: unexpected failure: %s\n", e.what());
    return 1;
  }
}
