"""The minimal pyzmq client of docs/protocol.md ("A minimal client"), run as the page has it
against a live gridscand; only its endpoint is changed to the daemon's (a free loopback port
rather than 5560, which another daemon on the machine may hold)."""

import os
import re
import subprocess
import sys

from conftest import PATIENCE_S


def example_code():
    with open(os.environ["GRIDSCAN_PROTOCOL_DOC"]) as f:
        page = f.read()
    section = page[page.index("## A minimal client"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_documented_minimal_client_runs(daemon, workdir):
    code = example_code()
    assert code.count('"tcp://127.0.0.1:5560"') == 1
    code = code.replace('"tcp://127.0.0.1:5560"', repr(daemon.tcp_control()))
    script = os.path.join(workdir, "minimal_client.py")
    with open(script, "w") as f:
        f.write(code)
    # Only pyzmq: the example must not need the gridscan package.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    done = subprocess.run([sys.executable, script], capture_output=True, text=True, env=env,
                          timeout=PATIENCE_S)
    assert done.returncode == 0, done.stderr
    lines = [line.split() for line in done.stdout.splitlines()]
    assert len(lines) == 2, done.stdout
    for view, line in enumerate(lines):
        patch_id, seen_view, dtype, encoding, size, unit = line
        assert int(seen_view) == view
        assert (dtype, encoding, unit) == ("f32", "zstd", "bytes")
        assert 0 < int(size) < 320 * 256 * 4
