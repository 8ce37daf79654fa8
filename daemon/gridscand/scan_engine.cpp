#include "daemon/gridscand/scan_engine.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <utility>

#include "daemon/server/protocol.h"
#include "pipeline/core/error.h"
#include "pipeline/core/format_number.h"

namespace gridscan::daemon {
namespace {

using nlohmann::json;
using protocol::Failure;

// A frame set waiting for the decoder: one, so that capture runs at most one view ahead.
constexpr std::size_t kQueuedViews = 1;
// Patches waiting for the store: two, so that a slow encode or write now and then (a shared core,
// an fsync) does not stop the decoder, while a store that keeps falling behind still holds back
// decode and capture rather than filling memory (a 1280x1024 patch is about 12 MB).
constexpr std::size_t kQueuedPatches = 2;

acquisition::ScanOptions scanOptions(const ScanConfig& config) {
  acquisition::ScanOptions options;
  options.capture.frame_timeout = std::chrono::milliseconds(config.frame_timeout_ms);
  options.decode.threads = config.decode_threads;
  return options;
}

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// A stage's queue: `item` appended once fewer than `bound` wait. An end marker never waits: the
// next stage takes items in order, so it cannot overtake a view.
template <class Item>
void put(std::mutex& mutex, std::condition_variable& changed, std::deque<Item>& queue,
         std::size_t bound, Item item) {
  std::unique_lock lock(mutex);
  if (!item.end) changed.wait(lock, [&] { return queue.size() < bound; });
  queue.push_back(std::move(item));
  changed.notify_all();
}

template <class Item>
Item take(std::mutex& mutex, std::condition_variable& changed, std::deque<Item>& queue) {
  std::unique_lock lock(mutex);
  changed.wait(lock, [&] { return !queue.empty(); });
  Item item = std::move(queue.front());
  queue.pop_front();
  changed.notify_all();
  return item;
}

json scanJson(const auto& s) {
  return {{"id", s.id},
          {"views", s.views},
          {"record", s.record},
          {"sequence", s.sequence},
          {"captured", s.captured},
          {"stored", s.stored},
          {"cancelled", s.cancelled},
          {"failed", s.failed}};
}

}  // namespace

ScanEngine::ScanEngine(Rig& rig, PatchStore& store, StreamPublisher& stream, Notifier& notifier,
                       const ScanConfig& config, StreamEncoding stream_encoding, int zstd_level,
                       json endpoints)
    : rig_(rig),
      store_(store),
      stream_(stream),
      notifier_(notifier),
      config_(config),
      stream_options_(stream_encoding == StreamEncoding::Raw
                          ? std::optional<GspOptions>(GspOptions{.compress = false})
                          : std::nullopt),
      store_options_{.zstd_level = zstd_level},
      endpoints_(std::move(endpoints)),
      scanner_(std::make_shared<acquisition::ViewScanner>(*rig.projector, *rig.camera, rig.model,
                                                          rig.sequence, scanOptions(config))) {
  // Scan ids go on from the store's, so that a restart does not give a stored scan's id again.
  for (const StoredPatch& p : store_.list())
    next_scan_id_ = std::max(next_scan_id_, p.metadata.scan_id + 1);
  devices_ = devicesSnapshot();
  acquisition_ = std::thread([this] { acquisitionLoop(); });
  decoder_ = std::thread([this] { decodeLoop(); });
  storer_ = std::thread([this] { storeLoop(); });
}

ScanEngine::~ScanEngine() {
  stop();
}

void ScanEngine::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    if (scan_) scan_->cancelled = true;
  }
  wake_.notify_all();
  queue_cv_.notify_all();
  if (acquisition_.joinable()) acquisition_.join();
  if (decoder_.joinable()) decoder_.join();
  if (storer_.joinable()) storer_.join();
}

json ScanEngine::devicesSnapshot() const {
  const drivers::CameraConfig& c = rig_.camera->config();
  json stage = nullptr;
  if (rig_.stage) stage = {{"uri", rig_.stage->id()}, {"position_deg", rig_.stage->position()}};
  return {{"camera",
           {{"uri", rig_.camera->id()},
            {"width", c.width},
            {"height", c.height},
            {"pixel_format", std::string(pixelFormatName(c.pixel_format))},
            {"exposure_us", c.exposure_us},
            {"trigger_mode", std::string(drivers::triggerModeName(c.trigger_mode))}}},
          {"projector",
           {{"uri", rig_.projector->id()},
            {"width", rig_.model.projector.intrinsics.width},
            {"height", rig_.model.projector.intrinsics.height}}},
          {"stage", stage},
          {"calibration", rig_.model_source},
          {"pattern", rig_.sequence.text()},
          {"patterns", rig_.sequence.count()}};
}

json ScanEngine::devices() const {
  std::lock_guard lock(mutex_);
  return devices_;
}

json ScanEngine::status() const {
  std::lock_guard lock(mutex_);
  return {{"state", scan_ ? "scanning" : "idle"},
          {"scan", scan_ ? scanJson(*scan_) : json(nullptr)},
          {"last_scan", last_scan_ ? scanJson(*last_scan_) : json(nullptr)},
          {"scans", scans_},
          {"errors", errors_},
          {"last_error", last_error_},
          {"published", stream_.sent()},
          {"store",
           {{"directory", store_.directory().string()},
            {"patches", store_.count()},
            {"bytes", store_.bytes()},
            {"max_bytes", store_.limits().max_bytes},
            {"max_patches", store_.limits().max_patches}}},
          {"endpoints", endpoints_}};
}

void ScanEngine::checkIdle() const {
  if (scan_)
    throw Failure(protocol::code::kBusy,
                  "scan: scan " + std::to_string(scan_->id) + " is running (view " +
                      std::to_string(scan_->captured) + " of " + std::to_string(scan_->views) +
                      "); cancel it or wait for its scan_done");
  if (stopping_) throw Failure(protocol::code::kBusy, "scan: the daemon is stopping");
}

std::uint64_t ScanEngine::startScan(const ScanRequest& request) {
  Job job;
  job.views = request.views.value_or(config_.views);
  job.exposure_us = request.exposure_us.value_or(config_.exposure_us);
  job.record = request.record;
  job.start_deg = request.start_deg;
  job.scanner = scanner_;
  if (job.views > 1 && !rig_.stage)
    throw Failure(protocol::code::kBadArgument,
                  "scan: " + std::to_string(job.views) +
                      " views need a stage, and this rig has none (devices.stage)");
  if (job.start_deg != 0 && !rig_.stage)
    throw Failure(protocol::code::kBadArgument,
                  "scan: 'start_deg' " + formatNumber(job.start_deg) +
                      " needs a stage, and this rig has none (devices.stage)");
  if (request.sequence && !(*request.sequence == rig_.sequence)) {
    // Only while idle: the scanner reads the camera's config, which a running scan may change.
    {
      std::lock_guard lock(mutex_);
      checkIdle();
    }
    // Checked before the reply, so that a sequence the rig cannot decode is the request's error
    // rather than the scan's. The projector loads it at each view's capture; a projector that
    // refuses it then fails the scan with a device_error naming it.
    try {
      checkFitsProjector(*request.sequence, rig_.model);
      job.scanner = std::make_shared<acquisition::ViewScanner>(
          *rig_.projector, *rig_.camera, rig_.model, *request.sequence, scanOptions(config_));
    } catch (const Error& e) {
      throw Failure(protocol::code::kBadArgument,
                    "scan: 'sequence' \"" + request.sequence->text() + "\": " + e.what());
    }
  }
  std::uint64_t id = 0;
  {
    std::lock_guard lock(mutex_);
    checkIdle();
    id = job.scan_id = next_scan_id_++;
    scan_ = ScanState{.id = id,
                      .views = job.views,
                      .record = job.record,
                      .sequence = job.scanner->decoder().sequence().text()};
    job_ = job;
    ++scans_;
  }
  wake_.notify_all();
  return id;
}

std::uint64_t ScanEngine::cancelScan() {
  std::lock_guard lock(mutex_);
  if (!scan_) throw Failure(protocol::code::kNotScanning, "cancel: no scan is running");
  scan_->cancelled = true;
  return scan_->id;
}

// Outside mutex_: sd_notify may block while systemd (or a test) has not read the socket, and the
// control socket must still be answered meanwhile.
void ScanEngine::notifyStatus() {
  std::string line;
  {
    std::lock_guard lock(mutex_);
    line = statusLine();
  }
  notifier_.status(line);
}

std::string ScanEngine::statusLine() const {
  const std::string stored = std::to_string(store_.count()) + " patches stored";
  if (!scan_) return "idle, " + stored;
  return "scan " + std::to_string(scan_->id) + ": " + std::to_string(scan_->captured) + " of " +
         std::to_string(scan_->views) + " views captured, " + stored;
}

void ScanEngine::acquisitionLoop() {
  for (;;) {
    std::optional<Job> job;
    {
      std::unique_lock lock(mutex_);
      const auto ready = [&] { return stopping_ || job_.has_value(); };
      if (const auto period = notifier_.watchdogPeriod())
        wake_.wait_for(lock, *period, ready);
      else
        wake_.wait(lock, ready);
      if (stopping_ && !job_) break;
      job = std::exchange(job_, std::nullopt);
    }
    notifier_.watchdog();
    if (job) runScan(*job);
  }
  push(endOf(0));  // scan 0: the decode and store threads' signal to finish
}

void ScanEngine::runScan(const Job& job) {
  stream_.publishEvent({{"event", "scan_started"}, {"scan_id", job.scan_id}, {"views", job.views}});
  notifyStatus();
  try {
    drivers::CameraConfig camera = rig_.camera->config();
    if (camera.exposure_us != job.exposure_us) {
      camera.exposure_us = job.exposure_us;
      rig_.camera->configure(camera);
    }
    // Started once for the scan: a restart per view cost about 75 ms (a new Aravis stream, the
    // camera's first trigger).
    acquisition::CaptureSession session = job.scanner->session();
    for (int view = 0; view < job.views; ++view) {
      {
        std::lock_guard lock(mutex_);
        if (scan_->cancelled) break;
      }
      const auto start = std::chrono::steady_clock::now();
      if (rig_.stage) rig_.stage->moveTo(std::fmod(job.start_deg + 360.0 * view / job.views, 360));
      PatchMetadata metadata;
      metadata.scan_id = job.scan_id;
      metadata.view = std::uint32_t(view);
      DecodeItem item;
      item.scan_id = job.scan_id;
      item.view = std::uint32_t(view);
      item.record = job.record;
      item.scanner = job.scanner;
      item.frames = session.capture(metadata);
      if (rig_.stage) item.pose = rig_.stage->poseGuess();
      item.capture_ms = millisecondsSince(start);
      push(std::move(item));
      {
        std::lock_guard lock(mutex_);
        ++scan_->captured;
        devices_ = devicesSnapshot();
      }
      notifyStatus();
      notifier_.watchdog();
    }
    session.stop();
  } catch (const Error& e) {
    fail(job.scan_id, std::nullopt, "device_error", e.what());
  }
  push(endOf(job.scan_id));
}

ScanEngine::DecodeItem ScanEngine::endOf(std::uint64_t scan_id) {
  DecodeItem item;
  item.scan_id = scan_id;
  item.end = true;
  return item;
}

void ScanEngine::push(DecodeItem item) {
  put(mutex_, queue_cv_, queue_, kQueuedViews, std::move(item));
}

void ScanEngine::decodeLoop() {
  for (;;) {
    DecodeItem item = take(mutex_, queue_cv_, queue_);
    if (item.end) {
      put(mutex_, store_cv_, store_queue_, kQueuedPatches,
          StoreItem{.scan_id = item.scan_id, .end = true});
      if (item.scan_id == 0) return;
    } else if (std::optional<StoreItem> decoded = decodeView(item)) {
      put(mutex_, store_cv_, store_queue_, kQueuedPatches, std::move(*decoded));
    }
  }
}

void ScanEngine::storeLoop() {
  for (;;) {
    StoreItem item = take(mutex_, store_cv_, store_queue_);
    if (item.end && item.scan_id == 0) return;
    if (item.end)
      finishScan();
    else
      storeView(item);
  }
}

// On the store thread, after the scan's last patch: scan_done follows every view_done.
void ScanEngine::finishScan() {
  ScanState done;
  {
    std::lock_guard lock(mutex_);
    done = *scan_;
    last_scan_ = done;
    scan_.reset();
  }
  stream_.publishEvent({{"event", "scan_done"},
                        {"scan_id", done.id},
                        {"views", done.views},
                        {"stored", done.stored},
                        {"cancelled", done.cancelled},
                        {"failed", done.failed}});
  notifyStatus();
}

std::optional<ScanEngine::StoreItem> ScanEngine::decodeView(DecodeItem& item) {
  try {
    const auto start = std::chrono::steady_clock::now();
    DepthPatch patch = item.scanner->decode(item.frames);
    StoreItem decoded{.scan_id = item.scan_id,
                      .view = item.view,
                      .capture_ms = item.capture_ms,
                      .decode_ms = millisecondsSince(start)};
    if (item.pose) patch.setPose(*item.pose);
    decoded.patch = std::move(patch);
    if (item.record) decoded.frames = std::move(item.frames);
    return decoded;
  } catch (const Error& e) {
    fail(item.scan_id, item.view, "view_error", e.what());
    return std::nullopt;
  }
}

void ScanEngine::storeView(StoreItem& item) {
  try {
    const auto start = std::chrono::steady_clock::now();
    const AddResult added =
        store_.add(std::move(*item.patch), store_options_, std::move(item.frames), stream_options_);
    const double store_ms = millisecondsSince(start);
    stream_.publishPatch(added.stream ? *added.stream : added.encoded);
    json event = {{"event", "view_done"},
                  {"scan_id", item.scan_id},
                  {"view", item.view},
                  {"patch_id", added.patch.id},
                  {"valid_count", added.patch.valid_count},
                  {"capture_ms", item.capture_ms},
                  {"decode_ms", item.decode_ms},
                  {"store_ms", store_ms}};
    if (!added.removed.empty()) event["removed"] = added.removed;
    stream_.publishEvent(event);
    {
      std::lock_guard lock(mutex_);
      ++scan_->stored;
    }
    notifyStatus();
  } catch (const Error& e) {
    fail(item.scan_id, item.view, "view_error", e.what());
  }
}

void ScanEngine::fail(std::uint64_t scan_id, std::optional<std::uint32_t> view,
                      std::string_view code, const std::string& message) {
  std::fprintf(stderr, "gridscand: scan %llu: %s\n", static_cast<unsigned long long>(scan_id),
               message.c_str());
  json event = {{"event", "error"}, {"scan_id", scan_id}, {"code", code}, {"message", message}};
  if (view) event["view"] = *view;
  stream_.publishEvent(event);
  std::lock_guard lock(mutex_);
  ++errors_;
  last_error_ = message;
  if (scan_ && scan_->id == scan_id) scan_->failed = true;
}

}  // namespace gridscan::daemon
