"""scripts/check-layers on planted trees: a clean one passes, and each rule broken once fails.

GRIDSCAN_CHECK_LAYERS names the script to test (ctest sets it); else the one in this checkout.
"""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(os.environ.get("GRIDSCAN_CHECK_LAYERS")
              or Path(__file__).resolve().parent / "../../scripts/check-layers").resolve()

# A file in every component, each including all it may (its own folder, the layers it may use, and
# headers the check leaves alone), with the internal headers used from inside their folders, and
# tests and bench including what no layer may.
CLEAN = {
    "pipeline/core/grid.h": ["<vector>", '"pipeline/internal/row_bands.h"'],
    "pipeline/internal/row_bands.h": ["<cstdint>"],
    "pipeline/decode/internal/simd.h": ['"pipeline/core/grid.h"', "<hwy/highway.h>"],
    "pipeline/decode/decode.cpp": ['"pipeline/decode/internal/simd.h"', '"simd_local.h"'],
    "sim/rig.h": ['"pipeline/core/grid.h"', '"sim/scene/scene.h"'],
    "sim/scene/scene.cpp": ['"sim/rig.h"', "<embree4/rtcore.h>"],
    "calib/board.cpp": ['"pipeline/core/grid.h"', '"calib/board.h"', "<opencv2/core.hpp>"],
    "drivers/camera.h": ['"pipeline/core/grid.h"', '"drivers/frame.h"'],
    "drivers/factory.cpp": ['"drivers/factory.h"', '"drivers/camera.h"'],
    "drivers/camera/v4l2/v4l2_camera.cpp": [
        '"pipeline/core/grid.h"', '"drivers/camera.h"', '"drivers/camera/v4l2/v4l2_camera.h"',
        "<linux/videodev2.h>"],
    "drivers/camera/aravis/aravis_camera.cpp": [
        '"drivers/camera.h"', '"drivers/camera/aravis/glib_handles.h"', "<arv.h>"],
    "drivers/projector/gpio/gpio_projector.cpp": ['"drivers/projector.h"', "<gpiod.h>"],
    "drivers/sim/simulated_camera.cpp": [
        '"pipeline/core/grid.h"', '"drivers/camera.h"', '"drivers/sim/simulated_camera.h"',
        '"sim/rig.h"'],
    "daemon/acquisition.cpp": ['"pipeline/core/grid.h"', '"drivers/factory.h"', '"daemon/store.h"'],
    "clients/cli/main.cpp": [
        '"pipeline/core/grid.h"', '"sim/rig.h"', '"calib/board.h"', '"drivers/factory.h"',
        '"daemon/store.h"', '"clients/cli/commands.h"'],
    "tools/simcam/main.cpp": [
        '"pipeline/core/grid.h"', '"sim/rig.h"', '"calib/board.h"', '"drivers/factory.h"',
        '"daemon/store.h"', '"tools/simcam/genicam_xml.h"', '"genicam_xml.h"'],
    "tools/simcam/genicam_xml.h.in": ["<cstddef>"],
    "tests/drivers/test_backends.cpp": [
        '"drivers/camera/aravis/glib_handles.h"', '"drivers/sim/simulated_camera.h"',
        '"pipeline/decode/internal/simd.h"', '"tests/support/error_text.h"', '"tools/x/y.h"'],
    "bench/decode/bench_decode.cpp": [
        '"pipeline/decode/internal/simd.h"', '"drivers/sim/simulated_camera.h"', '"bench/peer.h"'],
}
# Files the check does not read, each with an include it would report.
UNCHECKED = {
    "build/release/pipeline/core/generated.h": ['"drivers/camera.h"'],
    "out/pipeline/core/x.h": ['"drivers/camera.h"'],
    "pipeline/.cache/x.h": ['"drivers/camera.h"'],
    "pipeline/core/notes.md": ['"drivers/camera.h"'],
    "docs/example.cpp": ['"drivers/sim/simulated_camera.h"'],
    "drivers/camera/CMakeLists.txt": ['"drivers/camera/aravis/glib_handles.h"'],
}


def plant(root, files):
    for path, includes in files.items():
        (root / path).parent.mkdir(parents=True, exist_ok=True)
        (root / path).write_text("// planted\n\n" + "".join(f"#include {i}\n" for i in includes))


def check(*args, cwd=None):
    run = subprocess.run([str(SCRIPT), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    return run.returncode, run.stdout.splitlines(), run.stderr


@pytest.fixture
def clean_tree(tmp_path):
    plant(tmp_path, CLEAN | UNCHECKED)
    return tmp_path


def test_a_clean_tree_passes(clean_tree):
    assert check(clean_tree) == (0, [f"check-layers: {len(CLEAN)} files, no offences"], "")


# (file, the include it gets as its line 3, why check-layers says it may not)
OFFENCES = [
    ("pipeline/core/pose.h", '"drivers/camera.h"',
     "goes up from layer 1 (pipeline) to layer 3 (drivers)"),
    ("pipeline/core/camera_model.h", '"pipeline/core/../../drivers/camera.h"',
     "goes up from layer 1 (pipeline) to layer 3 (drivers)"),
    ("sim/view_renderer.cpp", '"drivers/frame.h"',
     "goes up from layer 2 (sim) to layer 3 (drivers)"),
    ("calib/solve.cpp", "<daemon/store.h>",
     "goes up from layer 2 (calib) to layer 5 (daemon)"),
    ("drivers/factory.cpp", '"drivers/camera/aravis/aravis_camera.h"',
     "goes up from layer 3 (drivers) to layer 4 (backend drivers/camera/aravis)"),
    ("drivers/sim/sim_screen.h", '"daemon/store.h"',
     "goes up from layer 4 (backend drivers/sim) to layer 5 (daemon)"),
    ("sim/simcam/main.cpp", '"drivers/sim/simcam_protocol.h"',
     "goes up from layer 2 (sim) to layer 4 (backend drivers/sim)"),
    ("sim/scene/scene.h", '"calib/board.h"',
     "crosses from layer 2 (sim) to its sibling layer 2 (calib)"),
    ("clients/cli/sim_command.cpp", '"tools/simcam/genicam_xml.h"',
     "crosses from layer 6 (clients) to its sibling layer 6 (tools)"),
    ("drivers/camera/v4l2/v4l2_camera.h", '"drivers/camera/aravis/glib_handles.h"',
     "crosses from backend drivers/camera/v4l2 to backend drivers/camera/aravis"),
    ("drivers/projector/gpio/gpio_projector.h", '"drivers/sim/sim_rig_state.h"',
     "crosses from backend drivers/projector/gpio to backend drivers/sim"),
    ("clients/cli/demo_command.cpp", '"drivers/sim/simulated_camera.h"',
     "layer 6 (clients) reaches into backend drivers/sim; use the factory (drivers/factory.h)"),
    ("daemon/acquisition.h", '"drivers/camera/aravis/aravis_camera.h"',
     "layer 5 (daemon) reaches into backend drivers/camera/aravis; use the factory "
     "(drivers/factory.h)"),
    ("daemon/scan.cpp", '"sim/rig.h"',
     "layer 5 (daemon) may not include layer 2 (sim); it may include pipeline, drivers, "
     "its own folder"),
    ("drivers/camera/v4l2/v4l2_camera.cpp", '"sim/rig.h"',
     "layer 4 (backend drivers/camera/v4l2) may not include layer 2 (sim); it may include "
     "pipeline, drivers, its own folder"),
    ("pipeline/io/gsp.cpp", '"tests/support/error_text.h"',
     "layer 1 (pipeline) includes from tests/, which no layer may include"),
    ("drivers/frame.cpp", '"pipeline/internal/row_bands.h"',
     "includes internal header of pipeline from outside it"),
    ("pipeline/core/grid.cpp", '"pipeline/decode/internal/simd.h"',
     "includes internal header of pipeline/decode from outside it"),
    ("clients/cli/main.cpp", '"drivers/camera/camera_common.h"',
     "layer 6 (clients) includes drivers/camera/camera_common.h, which is not in any layer: "
     "drivers/camera/ holds only backends, one folder each"),
]


@pytest.mark.parametrize("path, include, why", OFFENCES, ids=[o[0] for o in OFFENCES])
def test_each_rule_broken_once_fails(clean_tree, path, include, why):
    plant(clean_tree, {path: [include]})
    files = len(CLEAN | {path: None})
    assert check(clean_tree) == (1, [
        f"{path}:3: #include {include}: {why}", f"check-layers: 1 offence in {files} files"], "")


def test_a_file_in_no_layer_fails(clean_tree):
    plant(clean_tree, {"drivers/camera/camera_common.h": ["<string>"]})
    assert check(clean_tree) == (1, [
        "drivers/camera/camera_common.h: not in any layer: drivers/camera/ holds only backends, "
        "one folder each",
        f"check-layers: 1 offence in {len(CLEAN) + 1} files"], "")


def test_every_offence_is_reported(clean_tree):
    (clean_tree / "pipeline/core/pose.h").write_text(
        '#include <cmath>\n#include "drivers/camera.h"\n// #include "daemon/store.h"\n'
        '  #  include<sim/rig.h>\n#include "drivers/internal/queue.h"\n')
    plant(clean_tree, {
        "sim/scene/mesh.hpp": ['"calib/board.h"'],
        "calib/detect.cc": ['"sim/rig.h"'],
        "drivers/camera/v4l2/ioctl.c": ['"drivers/camera/aravis/arv_names.h"'],
        "tools/simcam/genicam_xml.h.in": ['"clients/cli/commands.h"'],
        "drivers/projector/stray.h": [],
    })
    code, out, err = check(clean_tree)
    assert (code, err) == (1, "")
    assert out == [
        "calib/detect.cc:3: #include \"sim/rig.h\": "
        "crosses from layer 2 (calib) to its sibling layer 2 (sim)",
        "drivers/camera/v4l2/ioctl.c:3: #include \"drivers/camera/aravis/arv_names.h\": "
        "crosses from backend drivers/camera/v4l2 to backend drivers/camera/aravis",
        "drivers/projector/stray.h: not in any layer: drivers/projector/ holds only backends, "
        "one folder each",
        "pipeline/core/pose.h:2: #include \"drivers/camera.h\": "
        "goes up from layer 1 (pipeline) to layer 3 (drivers)",
        "pipeline/core/pose.h:4: #include <sim/rig.h>: "
        "goes up from layer 1 (pipeline) to layer 2 (sim)",
        "pipeline/core/pose.h:5: #include \"drivers/internal/queue.h\": "
        "goes up from layer 1 (pipeline) to layer 3 (drivers)",
        "pipeline/core/pose.h:5: #include \"drivers/internal/queue.h\": "
        "includes internal header of drivers from outside it",
        "sim/scene/mesh.hpp:3: #include \"calib/board.h\": "
        "crosses from layer 2 (sim) to its sibling layer 2 (calib)",
        "tools/simcam/genicam_xml.h.in:3: #include \"clients/cli/commands.h\": "
        "crosses from layer 6 (tools) to its sibling layer 6 (clients)",
        f"check-layers: 9 offences in {len(CLEAN) + 5} files",
    ]


def test_the_default_root_is_the_scripts_repository(clean_tree, tmp_path_factory):
    (clean_tree / "scripts").mkdir()
    shutil.copy(SCRIPT, clean_tree / "scripts/check-layers")
    elsewhere = tmp_path_factory.mktemp("elsewhere")
    run = subprocess.run([str(clean_tree / "scripts/check-layers")], capture_output=True,
                         text=True, cwd=elsewhere)
    assert (run.returncode, run.stdout) == (0, f"check-layers: {len(CLEAN)} files, no offences\n")


@pytest.mark.parametrize("args, message", [
    (["one", "two"], "unrecognized arguments: two"),
    (["--strict"], "unrecognized arguments: --strict"),
    (["missing"], "ROOT missing is not a directory"),
    (["empty"], "ROOT empty holds none of the folders pipeline, sim, calib,"),
], ids=["two roots", "an unknown option", "a missing root", "a root without the folders"])
def test_a_bad_usage_exits_2(tmp_path, args, message):
    (tmp_path / "empty").mkdir()
    code, out, err = check(*args, cwd=tmp_path)
    assert (code, out) == (2, [])
    assert err.startswith("usage: check-layers [-h] [ROOT]\n")
    assert f"check-layers: error: {message}" in err


def test_an_unreadable_file_exits_2(clean_tree):
    (clean_tree / "pipeline/core/gone.h").symlink_to("nowhere.h")
    code, out, err = check(clean_tree)
    assert (code, out) == (2, [])
    assert err.startswith("check-layers: [Errno 2] No such file or directory: ")
    assert err.endswith("pipeline/core/gone.h'\n")


def test_help_shows_the_layers():
    code, out, err = check("--help")
    assert (code, out[0], err) == (0, "usage: check-layers [-h] [ROOT]", "")
    assert "4      drivers/camera/*/     pipeline, drivers" in out
