"""`pip install clients/python` works: into a venv under the build directory (with the system's
pyzmq and numpy, nothing fetched), the installed package imports without PYTHONPATH and reads a
file. The other tests import the source tree through PYTHONPATH instead."""

import os
import shutil
import subprocess
import sys

from conftest import PATIENCE_S, SENSOR, gsp_tool_ok


def run(*command, **options):
    done = subprocess.run(command, capture_output=True, text=True, timeout=PATIENCE_S, **options)
    assert done.returncode == 0, f"{' '.join(command)}:\n{done.stdout}\n{done.stderr}"
    return done.stdout


def test_pip_installs_the_package_into_a_venv(workdir):
    source = next(p for p in os.environ["PYTHONPATH"].split(os.pathsep)
                  if p.endswith(os.path.join("clients", "python")))
    # pip builds in the tree it is given, so it gets a copy, not the source tree.
    copy = os.path.join(workdir, "python")
    shutil.copytree(source, copy, ignore=shutil.ignore_patterns("__pycache__"))
    venv = os.path.join(workdir, "venv")
    run(sys.executable, "-m", "venv", "--system-site-packages", venv)
    python = os.path.join(venv, "bin", "python")
    run(python, "-m", "pip", "install", "--quiet", "--no-index", "--no-build-isolation", copy)
    patch = os.path.join(workdir, "truth.gsp")
    gsp_tool_ok("truth", SENSOR[0], SENSOR[1], 1, 0, patch)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = run(python, "-c", "import gridscan, sys; p = gridscan.read_gsp(sys.argv[1]); "
              "print(gridscan.__file__); print(p.valid_count)", patch, env=env, cwd=workdir)
    where, count = out.split()
    assert where.startswith(os.path.join(venv, "lib")), where
    assert int(count) > 0
