// ScanEngine: runs scans on the rig. Three threads, each handing on through a bounded queue: the
// acquisition loop moves the stage and captures each view (the acquisition library) and hands its
// frame set to the decode thread through a queue of one, so that the next view is captured while
// the last one decodes; the decode thread makes the patch and hands it to the store thread, which
// encodes it (zstd), writes it and publishes it. The store has a stage of its own so that capture
// waits only on decode, not on the encode as well (issue 16). Items keep their order through both
// queues, so patches are stored, and their events sent, in view order. One scan at a time.
//
// The acquisition loop is what systemd's watchdog watches: it sends WATCHDOG=1 after each view and
// while idle, so a capture that hangs stops the keep-alives.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "daemon/acquisition/view_scanner.h"
#include "daemon/config/daemon_config.h"
#include "daemon/gridscand/notifier.h"
#include "daemon/gridscand/rig.h"
#include "daemon/server/control_handler.h"
#include "daemon/server/stream_publisher.h"
#include "daemon/store/patch_store.h"

namespace gridscan::daemon {

class ScanEngine final : public Scanner {
 public:
  // All borrowed; they must outlive the engine. `endpoints` goes into status as it is.
  // `stream_encoding` (resolved, not Auto): what the stream sends of each patch, the store's zstd
  // bytes or the patch encoded once more with raw channels. `zstd_level`: the store's
  // (store.zstd_level).
  ScanEngine(Rig& rig, PatchStore& store, StreamPublisher& stream, Notifier& notifier,
             const ScanConfig& config, StreamEncoding stream_encoding, int zstd_level,
             nlohmann::json endpoints);
  ~ScanEngine() override;

  nlohmann::json status() const override;
  nlohmann::json devices() const override;
  std::uint64_t startScan(const ScanRequest& request) override;
  std::uint64_t cancelScan() override;

  // Cancels a running scan, lets the views in hand be decoded and stored, and joins the threads.
  void stop();

 private:
  struct Job {
    std::uint64_t scan_id = 0;
    int views = 1;
    double exposure_us = 0;
    bool record = false;
    double start_deg = 0;
    // The scan's sequence on the rig: the config's (scanner_), or the one the scan asked for.
    std::shared_ptr<acquisition::ViewScanner> scanner;
  };
  struct ScanState {
    std::uint64_t id = 0;
    int views = 0;
    bool record = false;
    std::string sequence;  // the pattern sequence's text form
    int captured = 0;
    int stored = 0;
    bool cancelled = false;
    bool failed = false;
  };
  // A captured view for the decode thread, or (end) the end of a scan.
  struct DecodeItem {
    std::uint64_t scan_id = 0;
    std::uint32_t view = 0;
    FrameSet frames;
    std::optional<Pose> pose;
    double capture_ms = 0;  // the stage's move and the view's frames, for view_done
    bool record = false;    // the frame set is stored with the patch
    std::shared_ptr<acquisition::ViewScanner> scanner;  // its job's, which decodes it
    bool end = false;
  };
  // A decoded view for the store thread, or (end) the end of a scan.
  struct StoreItem {
    std::uint64_t scan_id = 0;
    std::uint32_t view = 0;
    std::optional<DepthPatch> patch = std::nullopt;  // absent only in an end
    std::optional<FrameSet> frames = std::nullopt;   // a recorded view's
    double capture_ms = 0;
    double decode_ms = 0;
    bool end = false;
  };

  void acquisitionLoop();
  void decodeLoop();
  void storeLoop();
  void runScan(const Job& job);
  // Nothing when the decode failed (the scan was told).
  std::optional<StoreItem> decodeView(DecodeItem& item);
  void storeView(StoreItem& item);
  void finishScan();
  void push(DecodeItem item);
  static DecodeItem endOf(std::uint64_t scan_id);
  void fail(std::uint64_t scan_id, std::optional<std::uint32_t> view, std::string_view code,
            const std::string& message);
  void notifyStatus();
  // With mutex_ held.
  std::string statusLine() const;
  // With mutex_ held: protocol::Failure (busy) while a scan runs or the daemon stops.
  void checkIdle() const;
  nlohmann::json devicesSnapshot() const;

  Rig& rig_;
  PatchStore& store_;
  StreamPublisher& stream_;
  Notifier& notifier_;
  ScanConfig config_;
  // The stream's encoding when it is not the store's.
  std::optional<GspOptions> stream_options_;
  GspOptions store_options_;
  nlohmann::json endpoints_;
  std::shared_ptr<acquisition::ViewScanner> scanner_;  // for the config's pattern

  mutable std::mutex mutex_;
  std::condition_variable wake_;      // the acquisition loop: a job or stop
  std::condition_variable queue_cv_;  // the decode queue changed
  std::condition_variable store_cv_;  // the store queue changed
  std::optional<Job> job_;
  std::optional<ScanState> scan_;  // from startScan until its last patch is stored
  std::optional<ScanState> last_scan_;
  std::deque<DecodeItem> queue_;
  std::deque<StoreItem> store_queue_;
  std::uint64_t next_scan_id_ = 1;
  std::uint64_t scans_ = 0;
  std::uint64_t errors_ = 0;
  std::string last_error_;
  nlohmann::json devices_;
  bool stopping_ = false;
  std::thread acquisition_;
  std::thread decoder_;
  std::thread storer_;
};

}  // namespace gridscan::daemon
