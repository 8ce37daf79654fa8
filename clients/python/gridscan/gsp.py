"""The .gsp patch encoding (docs/formats.md): Camera, Pose, Patch, and the strict reader.

A decoder checks what the C++ one checks, in its order: the header (JSON rules, fields, camera,
pose, channels), then each payload's size, CRC-32 and zstd frame, and only then decodes, so a bad
file costs no more memory than its own size before it is known good.
"""

import json
import math
import os
import stat
import struct
import tempfile
import zlib

import numpy as np

from . import _json, _zstd
from .errors import GspError

MAGIC = b"GSPT"
PREAMBLE_BYTES = 12
MAX_HEADER_BYTES = 1 << 20
MAX_DIMENSION = 32768
VERSION = 1
CHANNEL_NAMES = ("depth", "confidence", "texture")
_DTYPE_SIZE = {"f32": 4, "u16": 2}
_RAY_TABLES = {}  # Camera._key() -> (ray_x, ray_y), the last few cameras'


class Camera:
    """Pinhole plus Brown-Conrady distortion (k1, k2, p1, p2, k3), OpenCV's convention."""

    def __init__(self, width, height, fx, fy, cx, cy, distortion):
        self.width, self.height = int(width), int(height)
        self.fx, self.fy, self.cx, self.cy = float(fx), float(fy), float(cx), float(cy)
        self.distortion = tuple(float(d) for d in distortion)
        self._rays = None

    def __repr__(self):
        return (f"Camera({self.width}x{self.height}, fx={self.fx}, fy={self.fy}, cx={self.cx}, "
                f"cy={self.cy}, distortion={list(self.distortion)})")

    def __eq__(self, other):
        return isinstance(other, Camera) and self._key() == other._key()

    def __hash__(self):
        return hash(self._key())

    def _key(self):
        return (self.width, self.height, self.fx, self.fy, self.cx, self.cy, self.distortion)

    def as_dict(self):
        return {"width": self.width, "height": self.height, "fx": self.fx, "fy": self.fy,
                "cx": self.cx, "cy": self.cy, "distortion": list(self.distortion)}

    def distort(self, x, y):
        """Normalized -> distorted normalized coordinates (arrays of float64)."""
        k1, k2, p1, p2, k3 = self.distortion
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        return (x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y)

    def _jacobian_det(self, x, y):
        k1, k2, p1, p2, k3 = self.distortion
        r2 = x * x + y * y
        radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
        dradial = k1 + r2 * (2 * k2 + 3 * k3 * r2)
        j00 = radial + 2 * x * x * dradial + 2 * p1 * y + 6 * p2 * x
        j01 = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y
        j11 = radial + 2 * y * y * dradial + 6 * p1 * y + 2 * p2 * x
        return j00 * j11 - j01 * j01

    def undistort(self, dx, dy):
        """The inverse of distort(): per point, Newton from the distorted point until a step's
        squared length is below 1e-32 or 20 steps, in the C++ reader's arithmetic order, so the
        ray table is the same to the bit."""
        dx = np.asarray(dx, dtype=np.float64)
        dy = np.asarray(dy, dtype=np.float64)
        if not any(self.distortion):
            return dx.copy(), dy.copy()
        k1, k2, p1, p2, k3 = self.distortion
        shape = dx.shape
        dx, dy = dx.ravel(), dy.ravel()
        x, y = dx.copy(), dy.copy()
        active = np.ones(x.shape, dtype=bool)
        with np.errstate(all="ignore"):
            for _ in range(20):
                if not active.any():
                    break
                xa, ya, tx, ty = x[active], y[active], dx[active], dy[active]
                xx, yy, xy = xa * xa, ya * ya, xa * ya
                r2 = xx + yy
                radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3))
                dradial = k1 + r2 * (2 * k2 + 3 * k3 * r2)
                ex = xa * radial + 2 * p1 * xy + p2 * (r2 + 2 * xx) - tx
                ey = ya * radial + p1 * (r2 + 2 * yy) + 2 * p2 * xy - ty
                j00 = radial + 2 * xx * dradial + 2 * p1 * ya + 6 * p2 * xa
                j01 = 2 * xy * dradial + 2 * p1 * xa + 2 * p2 * ya
                j11 = radial + 2 * yy * dradial + 6 * p1 * ya + 2 * p2 * xa
                det = j00 * j11 - j01 * j01
                sx = (j11 * ex - j01 * ey) / det
                sy = (j00 * ey - j01 * ex) / det
                x[active] = xa - sx
                y[active] = ya - sy
                done = sx * sx + sy * sy < 1e-32
                index = np.flatnonzero(active)
                active[index[done]] = False
        return x.reshape(shape), y.reshape(shape)

    def normalized_from_pixel(self, u, v):
        return self.undistort((np.asarray(u, dtype=np.float64) - self.cx) / self.fx,
                              (np.asarray(v, dtype=np.float64) - self.cy) / self.fy)

    def project(self, x, y, z):
        dx, dy = self.distort(x / z, y / z)
        return self.fx * dx + self.cx, self.fy * dy + self.cy

    def rays(self):
        """The ray table: (ray_x, ray_y), float32 arrays (height, width), the undistorted
        normalized coordinates of each pixel centre; the ray of pixel (u, v) is (x, y, 1)."""
        if self._rays is None:
            key = self._key()
            self._rays = _RAY_TABLES.get(key)
            if self._rays is None:
                v, u = np.mgrid[0:self.height, 0:self.width]
                x, y = self.normalized_from_pixel(u, v)
                self._rays = (x.astype(np.float32), y.astype(np.float32))
                for a in self._rays:
                    a.setflags(write=False)
                # Every patch of one camera shares its table, as CameraModel::shared does.
                if len(_RAY_TABLES) >= 8:
                    _RAY_TABLES.pop(next(iter(_RAY_TABLES)))
                _RAY_TABLES[key] = self._rays
        return self._rays

    def validate(self, what):
        """The C++ CameraIntrinsics::validate: ranges, then the distortion invertible over the
        image on 5 rings (the border at pixel edges, then 0.8 .. 0.2 of it towards the principal
        point), 65 points a side."""
        def fail(why):
            raise GspError(f"{what}: {why}")

        if not (0 < self.width <= MAX_DIMENSION and 0 < self.height <= MAX_DIMENSION):
            fail(f"image size {self.width}x{self.height} is outside 1..32768")
        if not all(math.isfinite(p) for p in (self.fx, self.fy, self.cx, self.cy)
                   + self.distortion):
            fail("a parameter is not a finite number")
        if self.fx <= 0 or self.fy <= 0:
            fail("focal lengths fx and fy must be positive")
        us, vs = [], []
        for ring in range(5):
            s = 1.0 - ring * 0.2
            u0, u1 = self.cx + s * (-0.5 - self.cx), self.cx + s * (self.width - 0.5 - self.cx)
            v0, v1 = self.cy + s * (-0.5 - self.cy), self.cy + s * (self.height - 0.5 - self.cy)
            for k in range(65):
                t = k / 64.0
                us += [u0 + t * (u1 - u0), u0 + t * (u1 - u0), u0, u1]
                vs += [v0, v1, v0 + t * (v1 - v0), v0 + t * (v1 - v0)]
        u, v = np.array(us), np.array(vs)
        with np.errstate(all="ignore"):
            x, y = self.normalized_from_pixel(u, v)
            pu, pv = self.project(x, y, np.ones_like(x))
            bad = ~(np.isfinite(x) & np.isfinite(y)) | ~(np.hypot(pu - u, pv - v) <= 1e-6) | \
                ~(self._jacobian_det(x, y) > 0)
        if bad.any():
            i = int(np.argmax(bad))
            fail(f"lens distortion is not invertible over the image (at pixel {u[i]:.6f}, "
                 f"{v[i]:.6f})")


class Pose:
    """A rigid transform, p_b = rotation @ p_a + translation (mm); a patch's is camera to world."""

    def __init__(self, rotation, translation):
        self.rotation = np.array(rotation, dtype=np.float64).reshape(3, 3)
        self.translation = np.array(translation, dtype=np.float64).reshape(3)
        self.rotation.setflags(write=False)
        self.translation.setflags(write=False)

    def __repr__(self):
        return f"Pose(rotation={self.rotation.tolist()}, translation={self.translation.tolist()})"

    def __eq__(self, other):
        return (isinstance(other, Pose) and np.array_equal(self.rotation, other.rotation)
                and np.array_equal(self.translation, other.translation))

    def matrix(self):
        """The 4 x 4 homogeneous matrix."""
        m = np.eye(4)
        m[:3, :3] = self.rotation
        m[:3, 3] = self.translation
        return m

    def is_rigid(self, tolerance=1e-6):
        r = self.rotation
        return bool(np.max(np.abs(r.T @ r - np.eye(3))) < tolerance
                    and abs(np.linalg.det(r) - 1.0) < tolerance
                    and np.all(np.isfinite(self.translation)))


def _read_camera(f):
    camera = Camera(f.integer("width", 1, MAX_DIMENSION), f.integer("height", 1, MAX_DIMENSION),
                    f.number("fx"), f.number("fy"), f.number("cx"), f.number("cy"),
                    f.numbers("distortion", 5))
    f.finish()
    camera.validate(f"{f.what}: {f.path_}" if f.path_ else f.what)
    return camera


def _read_pose(f):
    pose = Pose(f.numbers("rotation", 9), f.numbers("translation", 3))
    f.finish()
    if not pose.is_rigid():
        f.fail("rotation",
               "not a rotation matrix (must be orthonormal with determinant +1, to 1e-6)")
    return pose


def _read_metadata(f):
    m = {"patch_id": f.unsigned("patch_id"), "scan_id": f.unsigned("scan_id"),
         "view": f.integer("view", 0, 2**32 - 1),
         "timestamp_ns": f.integer("timestamp_ns", -2**63, 2**63 - 1),
         "exposure_us": f.number("exposure_us"), "pattern": f.string("pattern")}
    f.finish()
    return m


def _one_of(f, key, texts):
    value = f.string(key)
    if value not in texts:
        f.fail(key, "expected one of " + ", ".join(f'"{t}"' for t in texts) + f', got "{value}"')
    return value


class Header:
    """A parsed, checked .gsp header: width, height, camera, pose, metadata, valid_count and
    channels (a list of dicts with name, dtype, encoding, bytes, raw_bytes, crc32 (int), and for
    u16 scale and offset)."""

    def __init__(self, text, what):
        if len(text) > MAX_HEADER_BYTES:
            raise GspError(f"{what}: the header is {len(text)} bytes, more than {MAX_HEADER_BYTES}")
        f = _json.Fields(_json.parse(text, what), what, "")
        fmt = f.string("format")
        if fmt != "gsp":
            f.fail("format", f'expected "gsp", got "{fmt}"')
        version = f.integer("version", 0, 2**31 - 1)
        if version != VERSION:
            f.fail("version", f"version {version} is not supported (this build reads {VERSION})")
        self.width = f.integer("width", 1, MAX_DIMENSION)
        self.height = f.integer("height", 1, MAX_DIMENSION)
        units = f.string("units")
        if units != "mm":
            f.fail("units", f'expected "mm", got "{units}"')
        self.camera = _read_camera(f.object("camera"))
        if (self.camera.width, self.camera.height) != (self.width, self.height):
            f.fail("camera", f"the camera is {self.camera.width}x{self.camera.height} but the "
                   f"patch is {self.width}x{self.height}")
        self.pose = _read_pose(f.object("pose"))
        self.metadata = _read_metadata(f.object("metadata"))
        pixels = self.width * self.height
        self.valid_count = f.unsigned("valid_count")
        if self.valid_count > pixels:
            f.fail("valid_count", f"{self.valid_count} is more than the {pixels} pixels")
        listed = f.array("channels")
        self.channels = []
        seen = set()
        for i, entry in enumerate(listed):
            c = _json.Fields(entry, what, f"channels[{i}]")
            ch = {"name": _one_of(c, "name", CHANNEL_NAMES)}
            if ch["name"] in seen:
                c.fail("name", f'channel "{ch["name"]}" is listed twice')
            seen.add(ch["name"])
            ch["dtype"] = _one_of(c, "dtype", ("f32", "u16"))
            if ch["dtype"] == "u16" and ch["name"] != "depth":
                c.fail("dtype", "only the depth channel may be u16")
            ch["encoding"] = _one_of(c, "encoding", ("raw", "zstd"))
            ch["bytes"] = c.unsigned("bytes")
            ch["raw_bytes"] = c.unsigned("raw_bytes")
            size = _DTYPE_SIZE[ch["dtype"]]
            if ch["raw_bytes"] != pixels * size:
                c.fail("raw_bytes", f"{ch['raw_bytes']} is not width * height * {size} = "
                       f"{pixels * size}")
            if ch["encoding"] == "raw" and ch["bytes"] != ch["raw_bytes"]:
                c.fail("bytes", f"{ch['bytes']} differs from raw_bytes {ch['raw_bytes']} in a raw "
                       "channel")
            if ch["encoding"] == "zstd" and not (
                    0 < ch["bytes"] <= _zstd.compress_bound(ch["raw_bytes"])):
                c.fail("bytes", f"{ch['bytes']} is not a possible zstd size for {ch['raw_bytes']} "
                       "bytes")
            crc = c.string("crc32")
            if len(crc) != 8 or any(d not in "0123456789abcdefABCDEF" for d in crc):
                c.fail("crc32", f'expected 8 hex digits, got "{crc}"')
            ch["crc32"] = int(crc, 16)
            if ch["dtype"] == "u16":
                ch["scale"] = c.number("scale")
                ch["offset"] = c.number("offset")
                if ch["scale"] <= 0:
                    c.fail("scale", "must be positive")
                if not math.isfinite(ch["offset"] + 65535.0 * ch["scale"]):
                    c.fail("offset", "offset + 65535 * scale is not finite")
            c.finish()
            self.channels.append(ch)
        if "depth" not in seen:
            f.fail("channels", "there is no depth channel")
        f.finish()


def _check_stored(channel, stored, what):
    name = f'{what}: channel "{channel["name"]}": '
    if len(stored) != channel["bytes"]:
        raise GspError(f"{name}the header says {channel['bytes']} bytes but {len(stored)} were "
                       "given")
    crc = zlib.crc32(stored)
    if crc != channel["crc32"]:
        raise GspError(f"{name}checksum mismatch: the header says crc32 {channel['crc32']:08x}, "
                       f"the bytes give {crc:08x}")
    if channel["encoding"] == "zstd":
        frame, content = _zstd.frame_sizes(stored)
        if frame != len(stored):
            raise GspError(f"{name}the payload is not exactly one zstd frame")
        if content != channel["raw_bytes"]:
            raise GspError(f"{name}the zstd frame does not declare raw_bytes "
                           f"{channel['raw_bytes']} as its content size")


def _decode_channel(channel, stored, shape, what):
    if channel["encoding"] == "raw":
        raw = np.frombuffer(stored, dtype=np.uint8)
    else:
        raw, why = _zstd.decompress(stored, channel["raw_bytes"])
        if raw is None:
            raise GspError(f'{what}: channel "{channel["name"]}": zstd decompression {why}')
    dtype = np.dtype("<u2") if channel["dtype"] == "u16" else np.dtype("<f4")
    return raw.view(dtype).reshape(shape)


def decode_u16(codes, scale, offset):
    """docs/formats.md's compact depth: float32(offset + code * scale) in double, NaN for 0."""
    depth = (offset + codes.astype(np.float64) * scale).astype(np.float32)
    depth[codes == 0] = np.nan
    return depth


class Patch:
    """One view's depth-array patch, as read from a file, a get reply or the stream.

    depth: float32 (height, width), mm, the z coordinate in the camera frame, NaN = no point.
    confidence, texture: float32 (height, width) or None. camera: Camera. pose: Pose (camera to
    world). metadata: dict (patch_id, scan_id, view, timestamp_ns, exposure_us, pattern).
    The arrays are read-only: a Patch keeps the encoded form it came in, which save() writes.
    """

    def __init__(self, header, header_text, stored, what):
        self._header = header
        self._header_text = bytes(header_text)
        self._stored = [bytes(s) for s in stored]
        shape = (header.height, header.width)
        grids = {}
        for channel, data in zip(header.channels, self._stored):
            grid = _decode_channel(channel, data, shape, what)
            if channel["dtype"] == "u16":
                grid = decode_u16(grid, channel["scale"], channel["offset"])
            grid = grid.astype(np.float32)  # native order, its own memory
            grid.setflags(write=False)
            grids[channel["name"]] = grid
        depth = grids["depth"]
        if np.isinf(depth).any():
            raise GspError(f"{what}: the depth channel holds an infinite value")
        valid = int(np.count_nonzero(~np.isnan(depth)))
        if valid != header.valid_count:
            raise GspError(f'{what}: field "valid_count": the header says {header.valid_count} '
                           f"but the depth has {valid} points")
        self.depth = depth
        self.confidence = grids.get("confidence")
        self.texture = grids.get("texture")
        self.camera = header.camera
        self.pose = header.pose
        self.metadata = dict(header.metadata)
        self.channels = [c["name"] for c in header.channels]
        # How the depth came: dtype, encoding and for u16 its scale and offset.
        self.depth_encoding = next(dict(c) for c in header.channels if c["name"] == "depth")

    def __repr__(self):
        return (f"Patch(id={self.metadata['patch_id']}, scan={self.metadata['scan_id']}, "
                f"view={self.metadata['view']}, {self.width}x{self.height}, "
                f"{self.valid_count} points, channels={self.channels})")

    @property
    def width(self):
        return self._header.width

    @property
    def height(self):
        return self._header.height

    @property
    def valid_count(self):
        return self._header.valid_count

    @property
    def header(self):
        """The .gsp header as a dict (a fresh copy)."""
        return json.loads(self._header_text)

    def valid_mask(self):
        return ~np.isnan(self.depth)

    def to_points(self):
        """The points of the valid pixels, row-major, as an (N, 3) float32 array in the camera
        frame (mm): ray(u, v) * depth with the float32 ray table (docs/formats.md, "From depth
        to points"), so x = ray_x * depth and y = ray_y * depth in float32, z = depth."""
        rx, ry = self.camera.rays()
        mask = self.valid_mask()
        d = self.depth[mask]
        return np.stack([rx[mask] * d, ry[mask] * d, d], axis=1)

    def encoded(self):
        """(header text, [stored payloads]): the wire form, exactly as received or read."""
        return self._header_text, list(self._stored)

    def to_bytes(self):
        """The .gsp file's bytes."""
        preamble = MAGIC + struct.pack("<II", len(self._header_text),
                                       zlib.crc32(self._header_text))
        return b"".join([preamble, self._header_text, *self._stored])

    def save(self, path):
        """Writes the patch as a .gsp file, atomically: a hidden temporary file in the same
        directory, fsync'ed and renamed over `path`; on failure `path` is left as it was."""
        path = os.fspath(path)
        directory = os.path.dirname(os.path.abspath(path))
        fd, temporary = tempfile.mkstemp(prefix=f".{os.path.basename(path)}.tmp-",
                                         dir=directory)
        try:
            with os.fdopen(fd, "wb") as out:
                out.write(self.to_bytes())
                out.flush()
                os.fsync(out.fileno())
            os.chmod(temporary, 0o644)
            os.replace(temporary, path)
        except BaseException:
            try:
                os.unlink(temporary)
            except FileNotFoundError:
                pass
            raise
        dir_fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)


def decode_patch(header_text, payloads, what="wire message"):
    """A patch from its header (bytes or str) and channel payloads, checked as a file is."""
    if isinstance(header_text, str):
        header_text = header_text.encode("utf-8")
    header = Header(bytes(header_text), what)
    if len(payloads) != len(header.channels):
        raise GspError(f"{what}: the header lists {len(header.channels)} channels but "
                       f"{len(payloads)} were given")
    payloads = [bytes(p) for p in payloads]
    for channel, data in zip(header.channels, payloads):
        _check_stored(channel, data, what)
    return Patch(header, header_text, payloads, what)


def read_gsp(path):
    """A .gsp file's patch, every check of docs/formats.md made; GspError naming the file."""
    what = os.fspath(path)
    try:
        fd = os.open(what, os.O_RDONLY | os.O_CLOEXEC)
    except OSError as e:
        raise GspError(f"{what}: cannot open: {e.strerror}") from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        kind = "is a directory" if stat.S_ISDIR(info.st_mode) else "is not a regular file"
        raise GspError(f"{what}: {kind}, expected a file")
    with os.fdopen(fd, "rb") as f:
        size = info.st_size
        if size < PREAMBLE_BYTES:
            raise GspError(f"{what}: {size} bytes, too short for a .gsp file")
        preamble = f.read(PREAMBLE_BYTES)
        if preamble[:4] != MAGIC:
            raise GspError(f'{what}: not a .gsp file (the first 4 bytes are not "GSPT")')
        length, header_crc = struct.unpack("<II", preamble[4:])
        if not 1 <= length <= MAX_HEADER_BYTES:
            raise GspError(f"{what}: header length {length} is outside 1..{MAX_HEADER_BYTES}")
        if PREAMBLE_BYTES + length > size:
            raise GspError(f"{what}: header length {length} runs past the end of the "
                           f"{size}-byte file")
        text = f.read(length)
        if len(text) != length:
            raise GspError(f"{what}: the file ended early (was it changed while being read?)")
        if zlib.crc32(text) != header_crc:
            raise GspError(f"{what}: header checksum mismatch (the header is damaged)")
        header = Header(text, what)
        payload_bytes = size - PREAMBLE_BYTES - length
        declared = sum(c["bytes"] for c in header.channels)
        if declared != payload_bytes:
            raise GspError(f"{what}: the channels declare {declared} payload bytes but the file "
                           f"has {payload_bytes} "
                           f"({'trailing data' if declared < payload_bytes else 'truncated'})")
        payloads = []
        for channel in header.channels:
            data = f.read(channel["bytes"])
            if len(data) != channel["bytes"]:
                raise GspError(f"{what}: the file ended early (was it changed while being read?)")
            payloads.append(data)
    for channel, data in zip(header.channels, payloads):
        _check_stored(channel, data, what)
    return Patch(header, text, payloads, what)
