"""gridscan.read_gsp against the C++ reader and writer, with no daemon: files the C++ side wrote
read to the same bits, save() writes them back byte for byte, and every file the C++ reader
refuses the Python one refuses too, with the same message."""

import json
import os

import numpy as np
import pytest

import gridscan
from conftest import SENSOR, gsp_tool, gsp_tool_ok
from gsp_files import assert_equals_dump, dumps, join, split


@pytest.fixture(scope="module")
def truth(scratch):
    """The simulator's truth depth of the part scene's view 0 at SENSOR (lens distortion, NaN off
    the part), as the C++ writer writes it (f32, zstd), and re-encoded as u16 and raw."""
    directory = os.path.join(scratch, "truth")
    os.makedirs(directory)
    files = {"f32-zstd": os.path.join(directory, "truth.gsp")}
    gsp_tool_ok("truth", SENSOR[0], SENSOR[1], 1, 0, files["f32-zstd"])
    for variant, options in {"f32-raw": ["raw"], "u16-zstd": ["u16"],
                             "u16-raw": ["u16", "raw"]}.items():
        files[variant] = os.path.join(directory, f"truth-{variant}.gsp")
        gsp_tool_ok("reencode", files["f32-zstd"], files[variant], *options)
    return files


@pytest.mark.parametrize("variant", ["f32-zstd", "f32-raw", "u16-zstd", "u16-raw"])
def test_a_file_the_cpp_writer_wrote_reads_as_the_cpp_reader_reads_it(truth, workdir, variant):
    dump = os.path.join(workdir, "dump")
    gsp_tool_ok("dump", truth[variant], dump)
    patch = gridscan.read_gsp(truth[variant])
    dtype, encoding = variant.split("-")
    assert patch.depth_encoding["dtype"] == dtype
    assert patch.depth_encoding["encoding"] == encoding
    assert (patch.height, patch.width) == (SENSOR[1], SENSOR[0])
    assert patch.depth.dtype == np.float32
    assert 0 < patch.valid_count < patch.width * patch.height
    assert any(patch.camera.distortion), "the simulated lens distorts, so the rays are tested"
    assert_equals_dump(patch, dump)


def test_u16_depth_is_within_the_documented_bound_of_f32(truth):
    f32 = gridscan.read_gsp(truth["f32-raw"])
    u16 = gridscan.read_gsp(truth["u16-raw"])
    valid = f32.valid_mask()
    assert np.array_equal(valid, u16.valid_mask())
    d = f32.depth[valid].astype(np.float64)
    scale = u16.depth_encoding["scale"]
    assert scale == (d.max() - d.min()) / 65534
    error = np.abs(u16.depth[valid].astype(np.float64) - d)
    bound = (scale / 2 + 2**-24 * np.abs(d)) * (1 + 2**-20) + 2**-150
    assert np.all(error <= bound)
    assert error.max() > 0, "u16 is lossy, so the decoding was exercised"


@pytest.mark.parametrize("variant", ["f32-zstd", "u16-raw"])
def test_save_writes_the_file_back_bit_for_bit(truth, workdir, variant):
    out = os.path.join(workdir, "copy.gsp")
    gridscan.read_gsp(truth[variant]).save(out)
    with open(truth[variant], "rb") as a, open(out, "rb") as b:
        assert a.read() == b.read()
    assert [n for n in os.listdir(workdir)] == ["copy.gsp"], "no temporary file is left"
    gsp_tool_ok("dump", out, os.path.join(workdir, "dump"))


def test_save_replaces_a_file_atomically_and_fails_without_touching_it(truth, workdir):
    out = os.path.join(workdir, "patch.gsp")
    with open(out, "wb") as f:
        f.write(b"old")
    patch = gridscan.read_gsp(truth["f32-zstd"])
    patch.save(out)
    assert gridscan.read_gsp(out).to_bytes() == patch.to_bytes()
    with pytest.raises(OSError):
        patch.save(os.path.join(workdir, "no-such-directory", "patch.gsp"))
    assert sorted(os.listdir(workdir)) == ["patch.gsp"]


def test_the_arrays_are_read_only_so_save_writes_what_was_read(truth):
    patch = gridscan.read_gsp(truth["f32-zstd"])
    with pytest.raises(ValueError):
        patch.depth[0, 0] = 1.0


def _edit_header(data, change):
    header, _, payloads = split(data)
    change(header)
    return join(dumps(header), payloads)


def _edit_text(data, old, new):
    _, text, payloads = split(data)
    assert old in text
    return join(text.replace(old, new, 1), payloads)


def _nested(levels):
    # `levels` arrays inside each other as the value of an extra field of the root object.
    return lambda h: h.__setitem__("extra", json.loads("[" * levels + "]" * levels))


def _first_channel(change):
    return lambda h: change(h["channels"][0])


# name -> (how the f32 zstd truth file is damaged, the start of the message after the path)
DAMAGE = {
    "magic": (lambda d: b"GSPX" + d[4:], 'not a .gsp file (the first 4 bytes are not "GSPT")'),
    "too short": (lambda d: d[:5], "5 bytes, too short for a .gsp file"),
    "header length 0": (lambda d: d[:4] + b"\0\0\0\0" + d[8:], "header length 0 is outside"),
    "header past the end": (lambda d: d[:4] + (len(d)).to_bytes(4, "little") + d[8:],
                            "header length"),
    "header checksum": (lambda d: d[:20] + bytes([d[20] ^ 1]) + d[21:],
                        "header checksum mismatch"),
    "truncated": (lambda d: d[:-1], "the channels declare"),
    "trailing data": (lambda d: d + b"\0", "the channels declare"),
    "payload checksum": (lambda d: d[:-1] + bytes([d[-1] ^ 0x80]),
                         'channel "depth": checksum mismatch'),
    "not JSON": (lambda d: _edit_text(d, b'"units":"mm"', b'"units":mm'), "not valid JSON"),
    "NUL in the header": (lambda d: _edit_text(d, b'"units":"mm"', b'"units":"m\0"'),
                          "JSON text holds a NUL byte"),
    "repeated key": (lambda d: _edit_text(d, b'"units":"mm"', b'"units":"mm","units":"mm"'),
                     'field "units" appears twice in one object'),
    "unknown field": (lambda d: _edit_header(d, lambda h: h.__setitem__("colour", 1)),
                      'field "colour": unknown field (a typo?)'),
    # The root is level 0, so the innermost of 17 arrays in a root field is at level 17.
    "level 17": (lambda d: _edit_header(d, _nested(17)), "JSON nests deeper than 16 levels"),
    "level 16": (lambda d: _edit_header(d, _nested(16)), 'field "extra": unknown field (a typo?)'),
    "a scalar at level 17": (lambda d: _edit_header(
        d, lambda h: h.__setitem__("extra", json.loads("[" * 16 + "1" + "]" * 16))),
        "JSON nests deeper than 16 levels"),
    "version 2": (lambda d: _edit_header(d, lambda h: h.__setitem__("version", 2)),
                  'field "version": version 2 is not supported'),
    "format": (lambda d: _edit_header(d, lambda h: h.__setitem__("format", "ply")),
               'field "format": expected "gsp", got "ply"'),
    "a fraction for an integer": (lambda d: _edit_text(d, b'"width":320', b'"width":320.0'),
                                  'field "width": expected an integer in 1..32768, got 320.0'),
    "camera size": (lambda d: _edit_header(d, lambda h: h["camera"].__setitem__("width", 319)),
                    'field "camera": the camera is 319x256 but the patch is 320x256'),
    "camera focal length": (lambda d: _edit_header(d, lambda h: h["camera"].__setitem__("fx", 0)),
                            "camera: focal lengths fx and fy must be positive"),
    "lens not invertible": (
        lambda d: _edit_header(d, lambda h: h["camera"].__setitem__("distortion",
                                                                   [-3.0, 0, 0, 0, 0])),
        "camera: lens distortion is not invertible over the image (at pixel"),
    "pose not rigid": (lambda d: _edit_header(d, lambda h: h["pose"]["rotation"].__setitem__(0, 2)),
                       'field "pose.rotation": not a rotation matrix'),
    "valid_count": (lambda d: _edit_header(d, lambda h: h.__setitem__("valid_count",
                                                                      h["valid_count"] + 1)),
                    'field "valid_count": the header says'),
    "no depth channel": (lambda d: _edit_header(
        d, _first_channel(lambda c: c.__setitem__("name", "texture"))),
        'field "channels": there is no depth channel'),
    "scale on an f32 channel": (lambda d: _edit_header(
        d, _first_channel(lambda c: c.update(scale=1.0, offset=0.0))),
        'field "channels[0].scale": unknown field (a typo?)'),
    "zstd size over the bound": (lambda d: _edit_header(
        d, _first_channel(lambda c: c.__setitem__("bytes", 327680 + (327680 >> 8) + 1))),
        'field "channels[0].bytes": 328961 is not a possible zstd size for 327680 bytes'),
    "zstd size 0": (lambda d: _edit_header(d, _first_channel(lambda c: c.__setitem__("bytes", 0))),
                    'field "channels[0].bytes": 0 is not a possible zstd size'),
    "raw_bytes": (lambda d: _edit_header(
        d, _first_channel(lambda c: c.__setitem__("raw_bytes", 4))),
        'field "channels[0].raw_bytes": 4 is not width * height * 4 = 327680'),
    "crc32 text": (lambda d: _edit_header(
        d, _first_channel(lambda c: c.__setitem__("crc32", "12345g78"))),
        'field "channels[0].crc32": expected 8 hex digits, got "12345g78"'),
}


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_a_bad_file_is_refused_as_the_cpp_reader_refuses_it(truth, workdir, damage):
    change, expected = DAMAGE[damage]
    with open(truth["f32-zstd"], "rb") as f:
        data = change(f.read())
    path = os.path.join(workdir, "bad.gsp")
    with open(path, "wb") as f:
        f.write(data)
    with pytest.raises(gridscan.GspError) as refused:
        gridscan.read_gsp(path)
    message = str(refused.value)
    assert message.startswith(f"{path}: {expected}"), message
    code, cpp = gsp_tool("dump", path, os.path.join(workdir, "dump"))
    assert code == 1 and cpp.startswith("gsp_tool: "), cpp
    if damage != "not JSON":  # the JSON parsers word a syntax error each their own way
        assert message == cpp[len("gsp_tool: "):]


def test_a_missing_file_and_a_directory_are_named(workdir):
    missing = os.path.join(workdir, "none.gsp")
    with pytest.raises(gridscan.GspError, match=f"^{missing}: cannot open: No such file"):
        gridscan.read_gsp(missing)
    with pytest.raises(gridscan.GspError, match=f"^{workdir}: is a directory, expected a file$"):
        gridscan.read_gsp(workdir)
    for path, message in [(missing, f"{missing}: cannot open: No such file or directory"),
                          (workdir, f"{workdir}: is a directory, expected a file")]:
        assert gsp_tool("dump", path, os.path.join(workdir, "dump")) == \
            (1, f"gsp_tool: {message}"), "the C++ reader says the same"


def test_channels_in_another_order_read_as_the_cpp_reader_reads_them(truth, workdir):
    # The truth has only depth; a texture channel (a copy of depth's payload entry renamed) and
    # then the order texture, depth.
    with open(truth["f32-raw"], "rb") as f:
        header, _, payloads = split(f.read())
    texture = dict(header["channels"][0], name="texture")
    header["channels"] = [texture, header["channels"][0]]
    path = os.path.join(workdir, "reordered.gsp")
    with open(path, "wb") as f:
        f.write(join(dumps(header), [payloads[0], payloads[0]]))
    patch = gridscan.read_gsp(path)
    assert patch.channels == ["texture", "depth"]
    dump = os.path.join(workdir, "dump")
    gsp_tool_ok("dump", path, dump)
    assert_equals_dump(patch, dump)


def test_a_byte_order_mark_before_the_header_reads_in_both_readers(truth, workdir):
    with open(truth["f32-raw"], "rb") as f:
        _, text, payloads = split(f.read())
    path = os.path.join(workdir, "bom.gsp")
    with open(path, "wb") as f:
        f.write(join(b"\xef\xbb\xbf" + text, payloads))
    dump = os.path.join(workdir, "dump")
    gsp_tool_ok("dump", path, dump)
    assert_equals_dump(gridscan.read_gsp(path), dump)
