"""What the Python package's tests share: a live gridscand on the simulated rig and gsp_tool.

The package is imported from the source tree (ctest sets PYTHONPATH to clients/python), not
installed. ctest also names the programs: $GRIDSCAND, $GRIDSCAN_GSP_TOOL (tests/clients/python/
gsp_tool.cpp, the C++ reader and writer) and a scratch directory $GRIDSCAN_TEST_TMP.
"""

import os
import shutil
import signal
import subprocess
import tempfile
import time

import pytest

import gridscan

# The sensor of gridscand's own tests (tests/daemon/gridscand/gridscand_fixture.h), so that the
# truth and the tolerance are theirs.
SENSOR = (320, 256)
# Long enough for anything on a loaded machine; reaching it fails the test rather than hanging it.
PATIENCE_S = 120.0


def _required(name):
    value = os.environ.get(name)
    if not value:
        pytest.fail(f"${name} is not set (run this test through ctest)")
    return value


@pytest.fixture(scope="session")
def scratch():
    root = _required("GRIDSCAN_TEST_TMP")
    shutil.rmtree(root, ignore_errors=True)
    os.makedirs(root)
    return root


@pytest.fixture
def workdir(scratch, request):
    path = os.path.join(scratch, request.node.name)
    os.makedirs(path)
    return path


def gsp_tool(*args):
    """Runs gsp_tool; its (exit status, stderr)."""
    done = subprocess.run([_required("GRIDSCAN_GSP_TOOL"), *map(str, args)], capture_output=True,
                          text=True, timeout=PATIENCE_S)
    return done.returncode, done.stderr.strip()


def gsp_tool_ok(*args):
    code, err = gsp_tool(*args)
    assert code == 0, f"gsp_tool {' '.join(map(str, args))}: {err}"


class Daemon:
    """gridscand on the simulated rig at SENSOR, its spool in `directory`, ipc:// sockets in a
    short /tmp directory (unix socket paths are short) and loopback TCP on free ports; `server`
    is TOML appended to its [server] table."""

    def __init__(self, directory, server=""):
        self.directory = directory
        self.sockets = tempfile.mkdtemp(prefix="gridscand-py-")
        self.spool = os.path.join(directory, "spool")
        self.config = os.path.join(directory, "gridscand.toml")
        self.control = f"ipc://{self.sockets}/control"
        self.stream = f"ipc://{self.sockets}/stream"
        with open(self.config, "w") as f:
            f.write(f"[simulation]\nsensor = [{SENSOR[0]}, {SENSOR[1]}]\n"
                    f'[store]\ndirectory = "{self.spool}"\n'
                    f'[server]\ncontrol = ["{self.control}", "tcp://127.0.0.1:*"]\n'
                    f'stream = ["{self.stream}", "tcp://127.0.0.1:*"]\n' + server)
        self.log_path = os.path.join(directory, "gridscand.log")
        env = {k: v for k, v in os.environ.items() if k not in ("NOTIFY_SOCKET", "WATCHDOG_USEC")}
        with open(self.log_path, "wb") as log:
            self.process = subprocess.Popen([_required("GRIDSCAND"), "--config", self.config],
                                            stdout=log, stderr=subprocess.STDOUT, env=env)
        probe = gridscan.Client(self.control, timeout=1.0)
        deadline = time.monotonic() + PATIENCE_S
        while True:
            if self.process.poll() is not None:
                pytest.fail(f"gridscand exited with {self.process.returncode}:\n{self.log()}")
            try:
                self.status = probe.status()
                break
            except gridscan.GridscanError:
                if time.monotonic() > deadline:
                    self.stop()
                    pytest.fail(f"gridscand never answered status:\n{self.log()}")
        probe.close()

    def log(self):
        with open(self.log_path, errors="replace") as f:
            return f.read()

    def tcp_control(self):
        return next(e for e in self.status["endpoints"]["control"] if e.startswith("tcp://"))

    def client(self, **options):
        return gridscan.Client(self.control, **options)

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(PATIENCE_S)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        shutil.rmtree(self.sockets, ignore_errors=True)


@pytest.fixture(scope="module")
def daemon(scratch, request):
    directory = os.path.join(scratch, f"daemon-{request.module.__name__}")
    os.makedirs(directory)
    d = Daemon(directory)
    yield d
    d.stop()
    assert d.process.returncode == 0, f"gridscand did not stop cleanly:\n{d.log()}"
