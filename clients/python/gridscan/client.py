"""The client of gridscand's control and stream sockets (docs/protocol.md)."""

import collections
import json
import os
import shutil
import struct
import tempfile
import time

import zmq
from zmq.utils import z85

from .errors import GridscanError, ProtocolError, ScanError
from .gsp import decode_patch

PROTOCOL = 1
DEFAULT_TIMEOUT_S = 30.0
RECEIVE_QUEUE = 32  # stream messages a Subscriber holds unread


CurveKeys = collections.namedtuple("CurveKeys", "server_public client_public client_secret")
CurveKeys.__doc__ = """What a client needs to reach gridscand's tcp:// endpoints over CURVE: the
daemon's public key and the client's key pair, Z85 bytes."""

_MAX_KEY_FILE_BYTES = 1 << 20


def _read_one_key(path, kind):
    # The daemon's key-file format (docs/config.md): one Z85 key a line, # lines and blanks skipped.
    try:
        with open(path, "rb") as f:
            data = f.read(_MAX_KEY_FILE_BYTES + 1)
    except OSError as e:
        raise GridscanError(f"{path}: cannot read: {e.strerror}") from None
    if len(data) > _MAX_KEY_FILE_BYTES:
        raise GridscanError(f"{path}: more than the {_MAX_KEY_FILE_BYTES} bytes a CURVE key file "
                            "may have")
    keys = []
    for number, line in enumerate(data.split(b"\n"), 1):
        key = line.strip(b" \t\r")
        if not key or key.startswith(b"#"):
            continue
        try:
            valid = len(key) == 40 and len(z85.decode(key)) == 32
        except (ValueError, KeyError, struct.error):
            valid = False
        if not valid:
            raise GridscanError(f"{path}:{number}: not a CURVE key (40 characters of Z85, as "
                                "zmq_curve_keypair makes)")
        keys.append(key)
    if not keys:
        raise GridscanError(f"{path}: holds no key")
    if len(keys) != 1:
        raise GridscanError(f"{path}: holds {len(keys)} keys; {kind} holds one")
    return keys[0]


def load_curve_keys(server_key_file, client_key_file):
    """CurveKeys from key files in the daemon's format: one holding the daemon's public key, one
    holding this client's secret key (as the daemon's curve_secret_key holds its own); the
    client's public key is derived from it. GridscanError naming the file."""
    server_public = _read_one_key(server_key_file, "a public key file")
    client_secret = _read_one_key(client_key_file, "a secret key file")
    return CurveKeys(server_public, zmq.curve_public(client_secret), client_secret)


def _check_curve_endpoint(endpoint):
    if not endpoint.startswith("tcp://"):
        transport = endpoint.split("://", 1)[0]
        raise GridscanError(f"{endpoint}: CURVE keys are for tcp:// endpoints; gridscand serves "
                            f"{transport}:// without CURVE")


def _set_curve(socket, endpoint, curve):
    _check_curve_endpoint(endpoint)
    socket.curve_serverkey = curve.server_public
    socket.curve_publickey = curve.client_public
    socket.curve_secretkey = curve.client_secret


def _loads(frame, what):
    try:
        value = json.loads(bytes(frame))
    except (ValueError, UnicodeDecodeError) as e:
        raise GridscanError(f"{what}: not JSON: {e}") from None
    if not isinstance(value, dict):
        raise GridscanError(f"{what}: not a JSON object")
    return value


class Client:
    """One daemon's control socket (REQ), one request at a time.

    A request whose reply does not come within `timeout` seconds raises GridscanError naming the
    endpoint; the next request then uses a new socket, as a REQ socket that lost its reply cannot
    send again. An error reply raises ProtocolError with its code and message.

    With `curve` (CurveKeys, e.g. from load_curve_keys) both sockets speak CURVE; the endpoints
    must be tcp://. A handshake the daemon refuses raises GridscanError saying so as soon as
    ZeroMQ's socket monitor reports it, without waiting out the timeout.
    """

    def __init__(self, endpoint, timeout=DEFAULT_TIMEOUT_S, stream=None, context=None,
                 curve=None):
        """`stream`: the stream socket's endpoint; by default the daemon's own on the same
        transport as `endpoint` (from its status)."""
        self.endpoint = endpoint
        self.timeout = float(timeout)
        self._stream = stream
        self._context = context or zmq.Context.instance()
        self._curve = curve
        if curve is not None:
            _check_curve_endpoint(endpoint)
        self._socket = None
        self._monitor = None
        self._scan_stream = None  # scan()'s subscription, kept from one scan to the next

    def close(self):
        if self._monitor is not None:
            self._socket.disable_monitor()
            self._monitor.close(linger=0)
            self._monitor = None
        if self._socket is not None:
            self._socket.close(linger=0)
            self._socket = None
        if self._scan_stream is not None:
            self._scan_stream.close()
            self._scan_stream = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _control(self):
        if self._socket is None:
            s = self._context.socket(zmq.REQ)
            s.setsockopt(zmq.LINGER, 0)
            if self._curve is not None:
                _set_curve(s, self.endpoint, self._curve)
            # Before connect, so that the first handshake's failure is seen.
            self._monitor = s.get_monitor_socket(zmq.EVENT_HANDSHAKE_FAILED_NO_DETAIL |
                                                 zmq.EVENT_HANDSHAKE_FAILED_PROTOCOL |
                                                 zmq.EVENT_HANDSHAKE_FAILED_AUTH)
            self._socket = s
            try:
                s.connect(self.endpoint)
            except zmq.ZMQError as e:
                self.close()
                raise GridscanError(f"{self.endpoint}: cannot connect: {e}") from None
        return self._socket

    def _refusal(self):
        # A monitor event: [2-byte event id, 4-byte value], then the endpoint.
        frames = self._monitor.recv_multipart()
        event, value = struct.unpack("<HI", frames[0][:6])
        if event == zmq.EVENT_HANDSHAKE_FAILED_AUTH:
            return (f"the daemon refused this client's CURVE key (status {value}): its public "
                    "key is not in the daemon's server.curve_client_keys")
        give = "give it the daemon's public key and a client key pair"
        mismatch = (event == zmq.EVENT_HANDSHAKE_FAILED_PROTOCOL and
                    value == zmq.PROTOCOL_ERROR_ZMTP_MECHANISM_MISMATCH)
        if mismatch and self._curve is not None:
            return "the daemon does not speak CURVE there, and this client does"
        if mismatch:
            return f"the daemon speaks CURVE there and this client does not: {give}"
        detail = f"ZeroMQ handshake event {event:#x}, {value:#x}"
        if self._curve is not None:
            return (f"the CURVE handshake failed ({detail}; is the daemon's public key the "
                    "right one?)")
        # The daemon may close the connection before this client has read its greeting.
        return (f"the daemon ended the connection in the handshake ({detail}), as one serving "
                f"CURVE does to a client without keys: {give}")

    def exchange(self, frames):
        """The raw exchange: frames (bytes) out, the reply's frames back, nothing checked."""
        s = self._control()
        s.send_multipart(frames)
        # The reply, a refused handshake or the timeout, whichever comes first.
        poller = zmq.Poller()
        poller.register(s, zmq.POLLIN)
        poller.register(self._monitor, zmq.POLLIN)
        deadline = time.monotonic() + self.timeout
        refused = None
        while refused is None:
            left = deadline - time.monotonic()
            if left <= 0:
                break
            ready = dict(poller.poll(int(left * 1000) + 1))
            if s in ready:
                return s.recv_multipart(copy=True)
            if self._monitor in ready:
                refused = self._refusal()
        self.close()
        if refused is not None:
            raise GridscanError(f"{self.endpoint}: refused in the handshake: {refused}")
        raise GridscanError(f"{self.endpoint}: no reply within {self.timeout:g} s (is "
                            "gridscand running there?)")

    def request(self, command, **fields):
        """One request; (the reply's JSON, the frames after it). ProtocolError for an error."""
        frames = self.exchange([json.dumps({"protocol": PROTOCOL, "command": command,
                                            **fields}).encode()])
        reply = _loads(frames[0], f"{self.endpoint}: reply")
        if "error" in reply:
            error = reply["error"] if isinstance(reply["error"], dict) else {}
            raise ProtocolError(error.get("code", "?"), error.get("message", "?"))
        return reply, frames[1:]

    def status(self):
        return self.request("status")[0]["status"]

    def devices(self):
        return self.request("devices")[0]["devices"]

    def config(self):
        return self.request("config")[0]["config"]

    def list(self, scan_id=None):
        """The stored patches' entries (id, scan_id, view, ...), ascending id."""
        fields = {} if scan_id is None else {"scan_id": int(scan_id)}
        return self.request("list", **fields)[0]["patches"]

    def get(self, id, depth="f32", channels=None):
        """A stored patch, every checksum checked. depth: "f32" or "u16" (decoded to float32 by
        its scale and offset); channels: names to fetch ("depth" among them), None for all."""
        fields = {"id": int(id), "depth": depth}
        if channels is not None:
            fields["channels"] = list(channels)
        _, frames = self.request("get", **fields)
        if not frames:
            raise GridscanError(f"{self.endpoint}: patch {id}: no .gsp header frame")
        return decode_patch(frames[0], frames[1:], f"{self.endpoint}: patch {id}")

    def get_frames(self, id, directory):
        """Writes a recorded patch's frame set into `directory`, a new or empty directory, as the
        daemon stores it (frames.json and its PNGs: what `gridscan decode` reads), and returns
        its path. The files are staged in a hidden directory beside it and renamed into place,
        so `directory` has the whole set or nothing. ProtocolError not_found for a patch without
        a frame set. The PNGs' CRCs are not checked here; `gridscan decode` checks them."""
        reply, frames = self.request("get_frames", id=int(id))
        names = reply.get("files")
        what = f"{self.endpoint}: frame set of patch {id}"
        if not isinstance(names, list) or len(names) != len(frames):
            raise GridscanError(f"{what}: the reply lists {names!r} but has {len(frames)} files")
        for name in names:
            if not isinstance(name, str) or name in ("", ".", "..") or "/" in name:
                raise GridscanError(f"{what}: {name!r} is not a plain file name")
        directory = os.path.abspath(directory)
        if os.path.exists(directory) and (not os.path.isdir(directory) or os.listdir(directory)):
            raise GridscanError(f"{directory}: exists and is not an empty directory; not "
                                "replacing it")
        parent = os.path.dirname(directory)
        os.makedirs(parent, exist_ok=True)
        staging = tempfile.mkdtemp(prefix=f".{os.path.basename(directory)}.tmp-", dir=parent)
        try:
            for name, data in zip(names, frames):
                with open(os.path.join(staging, name), "wb") as f:
                    f.write(data)
            if os.path.isdir(directory):
                os.rmdir(directory)
            os.rename(staging, directory)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
        return directory

    def delete(self, id):
        return self.request("delete", id=int(id))[0]["deleted"]

    def cancel(self):
        return self.request("cancel")[0]["scan_id"]

    def start_scan(self, views=None, exposure_us=None, record=False, sequence=None):
        """Starts a scan and returns its id, without following it. `record`: the daemon keeps
        each view's frame set with its patch (get_frames fetches it). `sequence`: a pattern
        sequence's text for this scan instead of the daemon's (devices()["pattern"])."""
        fields = {}
        if views is not None:
            fields["views"] = int(views)
        if exposure_us is not None:
            fields["exposure_us"] = exposure_us
        if record:
            fields["record"] = True
        if sequence is not None:
            fields["sequence"] = sequence
        return self.request("scan", **fields)[0]["scan_id"]

    def stream_endpoint(self):
        if self._stream is None:
            transport = self.endpoint.split("://", 1)[0] + "://"
            for e in self.status()["endpoints"]["stream"]:
                if e.startswith(transport):
                    self._stream = e
                    break
            else:
                raise GridscanError(f"{self.endpoint}: the daemon has no {transport} stream "
                                    "endpoint")
        return self._stream

    def subscribe(self):
        """A Subscriber on the daemon's stream, patches and events."""
        return Subscriber(self.stream_endpoint(), context=self._context, curve=self._curve)

    def scan(self, views=None, exposure_us=None, record=False, sequence=None):
        """Starts a scan and yields its patches, in view order, as each arrives.

        It subscribes to the stream before it sends `scan`, and keeps that subscription for the
        client's later scans. A patch the stream did not bring (ZeroMQ's slow joiner, or a
        subscriber too far behind) is fetched by id from `list`, so none is lost. Ends on the
        scan's scan_done, or, if the stream missed that too, once `status` says the scan is
        over. Raises ScanError on the scan's error event, or at the end when the scan failed
        though the stream brought no error event. When neither the stream nor the status moves
        for the client's timeout, raises GridscanError.
        """
        if self._scan_stream is None:
            self._scan_stream = self.subscribe()
        stream = self._scan_stream
        stream.drain()  # what other scans sent since this client's last one
        scan_id = self.start_scan(views, exposure_us, record, sequence)
        received = {}  # view -> Patch from the stream, not yet yielded
        yielded = set()  # views

        def missed(up_to=None):
            # The stored patches of the scan not yet yielded, before view `up_to` (or all).
            out = []
            for entry in self.list(scan_id):
                view = entry["view"]
                if view not in yielded and (up_to is None or view < up_to):
                    patch = received.pop(view, None)
                    out.append(patch if patch is not None else self.get(entry["id"]))
            return out

        def failed():
            # The stream missed the error event; status has the message but not the code.
            raise ScanError({"event": "error", "scan_id": scan_id, "code": None,
                             "message": "failed; the daemon's last error: "
                                        f"{self.status()['last_error']}"})

        quiet_since = time.monotonic()
        while True:
            message = stream.next(min(1.0, self.timeout))
            if message is None:
                status = self.status()
                running = status["scan"] is not None and status["scan"].get("id") == scan_id
                if not running:
                    for patch in missed():
                        yielded.add(patch.metadata["view"])
                        yield patch
                    last = status["last_scan"]
                    if last is not None and last.get("id") == scan_id and last.get("failed"):
                        failed()
                    return
                if time.monotonic() - quiet_since > self.timeout:
                    raise GridscanError(f"{self.endpoint}: scan {scan_id}: nothing on the "
                                        f"stream for {self.timeout:g} s")
                continue
            quiet_since = time.monotonic()
            kind, value = message
            if kind == "patch":
                if value.metadata["scan_id"] == scan_id:
                    received[value.metadata["view"]] = value
                continue
            if value.get("scan_id") != scan_id:
                continue
            event = value.get("event")
            if event == "error":
                raise ScanError(value)
            if event == "view_done":
                view = value["view"]
                if view in yielded:
                    continue
                if any(v not in yielded for v in range(view)):
                    for patch in missed(view):
                        yielded.add(patch.metadata["view"])
                        yield patch
                patch = received.pop(view, None)
                yielded.add(view)
                yield patch if patch is not None else self.get(value["patch_id"])
            elif event == "scan_done":
                for patch in missed():
                    yielded.add(patch.metadata["view"])
                    yield patch
                if value.get("failed"):
                    failed()
                return


class Subscriber:
    """The stream socket (SUB): next() gives ("patch", Patch) or ("event", dict)."""

    def __init__(self, endpoint, patches=True, context=None, curve=None):
        """`curve`: CurveKeys for a tcp:// endpoint served over CURVE; a refused subscriber just
        receives nothing."""
        self.endpoint = endpoint
        self._socket = (context or zmq.Context.instance()).socket(zmq.SUB)
        self._socket.setsockopt(zmq.LINGER, 0)
        if curve is not None:
            try:
                _set_curve(self._socket, endpoint, curve)
            except GridscanError:
                self._socket.close(linger=0)
                raise
        # At most this many messages wait here unread (each may be a whole patch); beyond it
        # ZeroMQ drops live messages, which a client that must have every patch fetches by id.
        self._socket.setsockopt(zmq.RCVHWM, RECEIVE_QUEUE)
        self._socket.setsockopt(zmq.SUBSCRIBE, b"event")
        if patches:
            self._socket.setsockopt(zmq.SUBSCRIBE, b"patch")
        try:
            self._socket.connect(endpoint)
        except zmq.ZMQError as e:
            self._socket.close(linger=0)
            raise GridscanError(f"{endpoint}: cannot connect: {e}") from None

    def close(self):
        self._socket.close(linger=0)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def drain(self):
        """Drops every message waiting, unread."""
        while self._socket.poll(0, zmq.POLLIN):
            self._socket.recv_multipart(copy=False)

    def next(self, timeout):
        """The next message, or None when none came within `timeout` seconds."""
        if not self._socket.poll(int(timeout * 1000), zmq.POLLIN):
            return None
        frames = self._socket.recv_multipart()
        what = f"{self.endpoint}: stream message"
        if len(frames) == 2 and frames[0] == b"event":
            return "event", _loads(frames[1], what)
        if len(frames) >= 2 and frames[0] == b"patch":
            return "patch", decode_patch(frames[1], frames[2:], what)
        raise GridscanError(f"{what}: neither an event nor a patch ({len(frames)} frames)")


def wait_until_idle(client, timeout=120.0, interval=0.1):
    """Asks the status until the daemon is idle; GridscanError if it is not within `timeout`."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if client.status()["state"] == "idle":
            return
        time.sleep(interval)
    raise GridscanError(f"{client.endpoint}: still scanning after {timeout:g} s")
