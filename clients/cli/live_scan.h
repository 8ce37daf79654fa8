// The live source of `gridscan process --from ENDPOINT --scan ID|new`: a scan's patches from
// gridscand as they are stored, each handed to the chain as it comes, in view order. The stream
// may lose messages (docs/protocol.md), so what it lacks is fetched by id: the patches stored
// before the subscription are listed and fetched, a view_done whose patch did not come is fetched,
// and at the scan's end a last list fetches any gap. No patch is taken twice.
#pragma once

#include <cstdint>
#include <optional>

#include "clients/cli/daemon_endpoint.h"
#include "clients/cli/view_chain.h"
#include "clients/client/client.h"

namespace gridscan::cli {

struct LiveScanOptions {
  DaemonOptions daemon;
  std::optional<std::uint64_t> scan_id;  // none: start a scan of `scan` and follow it
  client::ScanOptions scan;
};

// Follows the scan until it ends, adding each view to `chain`. Throws gridscan::Error naming the
// scan when the daemon knows no such scan, when it reports an error event for it, or when it
// ended cancelled or failed, so that nothing is merged from a scan that did not finish.
void followScan(const LiveScanOptions& options, ViewChain& chain);

}  // namespace gridscan::cli
