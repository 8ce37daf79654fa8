"""gridscan: the Python client of gridscand and a reader of .gsp patch files.

    client = gridscan.Client("tcp://127.0.0.1:5560")
    for patch in client.scan(views=8):
        patch.depth, patch.to_points(), patch.save("view.gsp")
    gridscan.read_gsp("view.gsp")

docs/protocol.md is the protocol, docs/formats.md the .gsp encoding, docs/python.md this package.
"""

from .client import Client, CurveKeys, Subscriber, load_curve_keys, wait_until_idle
from .errors import GridscanError, GspError, ProtocolError, ScanError
from .gsp import Camera, Patch, Pose, decode_patch, read_gsp

__all__ = ["Camera", "Client", "CurveKeys", "GridscanError", "GspError", "Patch", "Pose",
           "ProtocolError", "ScanError", "Subscriber", "decode_patch", "load_curve_keys",
           "read_gsp", "wait_until_idle"]
