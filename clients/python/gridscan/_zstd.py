"""The few zstd calls a .gsp reader needs, from the system's libzstd through ctypes.

Python's standard library has no zstd before 3.14, and a binding package would be a compiled part;
libzstd.so.1 is on every system that has gridscan.
"""

import ctypes
import ctypes.util

import numpy as np

from .errors import GspError

# ZSTD_getFrameContentSize's answers that are not a size.
_CONTENTSIZE_UNKNOWN = 2**64 - 1
_CONTENTSIZE_ERROR = 2**64 - 2

_library = None


def _lib():
    global _library
    if _library is None:
        name = ctypes.util.find_library("zstd") or "libzstd.so.1"
        try:
            lib = ctypes.CDLL(name)
        except OSError as e:
            raise GspError(f"cannot load libzstd ({name}) for a zstd channel: {e}") from None
        size_t, void_p = ctypes.c_size_t, ctypes.c_void_p
        lib.ZSTD_isError.restype = ctypes.c_uint
        lib.ZSTD_isError.argtypes = [size_t]
        lib.ZSTD_getErrorName.restype = ctypes.c_char_p
        lib.ZSTD_getErrorName.argtypes = [size_t]
        lib.ZSTD_findFrameCompressedSize.restype = size_t
        lib.ZSTD_findFrameCompressedSize.argtypes = [void_p, size_t]
        lib.ZSTD_getFrameContentSize.restype = ctypes.c_ulonglong
        lib.ZSTD_getFrameContentSize.argtypes = [void_p, size_t]
        lib.ZSTD_decompress.restype = size_t
        lib.ZSTD_decompress.argtypes = [void_p, size_t, void_p, size_t]
        _library = lib
    return _library


def compress_bound(size):
    """ZSTD_compressBound, as docs/formats.md states it."""
    return size + (size >> 8) + (((128 << 10) - size) >> 11 if size < (128 << 10) else 0)


def _pointer(data):
    return ctypes.cast(ctypes.c_char_p(data), ctypes.c_void_p)


def frame_sizes(data):
    """(the size of the first frame, its declared content size or None); None for no frame."""
    lib = _lib()
    frame = lib.ZSTD_findFrameCompressedSize(_pointer(data), len(data))
    if lib.ZSTD_isError(frame):
        return None, None
    content = lib.ZSTD_getFrameContentSize(_pointer(data), len(data))
    if content in (_CONTENTSIZE_UNKNOWN, _CONTENTSIZE_ERROR):
        content = None
    return frame, content


def decompress(data, raw_bytes):
    """The frame's content into a new uint8 array of raw_bytes; (array, None) or (None, why)."""
    lib = _lib()
    out = np.empty(raw_bytes, dtype=np.uint8)
    size = lib.ZSTD_decompress(out.ctypes.data_as(ctypes.c_void_p), raw_bytes, _pointer(data),
                               len(data))
    if lib.ZSTD_isError(size):
        return None, "failed: " + lib.ZSTD_getErrorName(size).decode()
    if size != raw_bytes:
        return None, f"gave {size} bytes, not {raw_bytes}"
    return out, None
