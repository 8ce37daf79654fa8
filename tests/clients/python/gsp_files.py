"""Helpers to take .gsp files apart, change them and put them together again, and to compare the
Python reader's patch with what the C++ reader dumped (gsp_tool dump)."""

import json
import os
import struct
import zlib

import numpy as np


def split(data):
    """(header dict, header bytes, payloads) of a .gsp file's bytes."""
    length = struct.unpack("<I", data[4:8])[0]
    text = data[12:12 + length]
    header = json.loads(text)
    payloads, at = [], 12 + length
    for channel in header["channels"]:
        payloads.append(data[at:at + channel["bytes"]])
        at += channel["bytes"]
    return header, text, payloads


def join(text, payloads):
    """A .gsp file of header text (bytes) and payloads, with a correct header CRC."""
    return b"".join([b"GSPT", struct.pack("<II", len(text), zlib.crc32(text)), text, *payloads])


def dumps(header):
    return json.dumps(header, separators=(",", ":")).encode()


def bits(array):
    """An array's bits, so that NaNs compare and -0 differs from 0."""
    return np.ascontiguousarray(array).view(np.uint32)


def load_dump(directory, shape):
    """What gsp_tool dump wrote: {name: array} and its fields.json."""
    with open(os.path.join(directory, "fields.json")) as f:
        fields = json.load(f)
    grids = {}
    for name in ("depth", "confidence", "texture", "rays_x", "rays_y"):
        path = os.path.join(directory, f"{name}.f32")
        if os.path.exists(path):
            grids[name] = np.fromfile(path, dtype="<f4").reshape(shape)
    grids["points"] = np.fromfile(os.path.join(directory, "points.f32"), dtype="<f4").reshape(-1, 3)
    return grids, fields


def assert_equals_dump(patch, directory):
    """The Python patch holds exactly what the C++ reader read: every grid and the ray table to
    the bit, the points of DepthPatch::point to the bit, camera, pose, metadata and count."""
    grids, fields = load_dump(directory, (patch.height, patch.width))
    assert np.array_equal(bits(patch.depth), bits(grids["depth"]))
    for name in ("confidence", "texture"):
        ours = getattr(patch, name)
        assert (ours is not None) == fields["channels"][name], name
        if ours is not None:
            assert np.array_equal(bits(ours), bits(grids[name])), name
    rays_x, rays_y = patch.camera.rays()
    assert np.array_equal(bits(rays_x), bits(grids["rays_x"]))
    assert np.array_equal(bits(rays_y), bits(grids["rays_y"]))
    points = patch.to_points()
    assert points.shape == grids["points"].shape
    assert np.array_equal(bits(points), bits(grids["points"]))
    assert patch.camera.as_dict() == fields["camera"]
    assert patch.pose.rotation.ravel().tolist() == fields["rotation"]
    assert patch.pose.translation.tolist() == fields["translation"]
    assert patch.metadata == fields["metadata"]
    assert patch.valid_count == fields["valid_count"]
