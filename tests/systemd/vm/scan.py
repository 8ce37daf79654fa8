"""vm.systemd_unit's client (tests/systemd/vm/guest.sh): gridscand, run by its unit, through the
Python client over the unit's ipc socket.

  scan.py scan    one scan of one view; prints "PATCH_ID FINITE TOTAL" and fails unless exactly
                  one patch came with finite depth values
  scan.py list    prints the stored patches' ids, one a line
"""
import sys

import numpy as np

import gridscan

ENDPOINT = "ipc:///run/gridscan/control"
# Generous: TCG runs the simulator and the decode some ten times slower than the host.
TIMEOUT_S = 300


def main(argv):
    with gridscan.Client(ENDPOINT, timeout=TIMEOUT_S) as client:
        if argv == ["scan"]:
            patches = list(client.scan(views=1))
            if len(patches) != 1:
                sys.exit(f"scan.py: the scan of 1 view brought {len(patches)} patches")
            patch = patches[0]
            finite = int(np.count_nonzero(np.isfinite(patch.depth)))
            print(patch.metadata["patch_id"], finite, patch.depth.size)
            if finite == 0:
                sys.exit(f"scan.py: {patch!r} has no finite depth value")
        elif argv == ["list"]:
            for entry in client.list():
                print(entry["id"])
        else:
            sys.exit("usage: scan.py scan | list")


if __name__ == "__main__":
    main(sys.argv[1:])
