"""gridscan.Client against a live gridscand on the simulated rig (real ZeroMQ sockets, a real
spool): a scan yields its patches and their depth matches the simulator's truth within the
decoding tolerance of gridscand's own test, the spool's files (written by the C++ store) read as
the C++ reader reads them, and the error paths give the documented codes."""

import json
import os

import numpy as np
import pytest

import gridscan
from conftest import SENSOR, gsp_tool_ok
from gsp_files import assert_equals_dump, bits, dumps, join, split

VIEWS = 4


def compare_with_truth(patch, views, workdir):
    """tests/daemon/gridscand's compareWithTruth: the truth (gsp_tool truth, the same renderer
    and view) against the patch over the pixels valid in both."""
    path = os.path.join(workdir, f"truth-{views}-{patch.metadata['view']}.gsp")
    gsp_tool_ok("truth", SENSOR[0], SENSOR[1], views, patch.metadata["view"], path)
    truth = gridscan.read_gsp(path)
    t, d = truth.valid_mask(), patch.valid_mask()
    both = t & d
    error = patch.depth[both].astype(np.float64) - truth.depth[both].astype(np.float64)
    return truth, {"truth_valid": int(t.sum()), "both": int(both.sum()),
                   "decoded_only": int((d & ~t).sum()),
                   "rms_mm": float(np.sqrt(np.mean(error**2))) if both.any() else float("nan")}


@pytest.fixture(scope="module")
def scanned(daemon):
    """A VIEWS-view scan through Client.scan, as yielded."""
    client = daemon.client()
    patches = list(client.scan(views=VIEWS))
    gridscan.wait_until_idle(client)
    return patches


def test_scan_yields_each_view_matching_the_simulators_truth(daemon, scanned, workdir):
    assert [p.metadata["view"] for p in scanned] == list(range(VIEWS))
    scan_id = scanned[0].metadata["scan_id"]
    for patch in scanned:
        view = patch.metadata["view"]
        assert patch.metadata["scan_id"] == scan_id
        assert patch.metadata["exposure_us"] == 10000
        assert patch.metadata["pattern"] == \
            "het:steps=4;periods=20,22,24;orient=v;bits=8;gamma=2.2;size=912x1140"
        assert patch.depth.dtype == np.float32 and patch.depth.shape == (SENSOR[1], SENSOR[0])
        assert patch.confidence is not None and patch.texture is not None
        truth, c = compare_with_truth(patch, VIEWS, workdir)
        print(f"view {view}: {c['both']} of {c['truth_valid']} truth pixels decoded, RMS "
              f"{1e3 * c['rms_mm']:.1f} um, {c['decoded_only']} decoded off truth")
        # The tolerance of tests/daemon/gridscand/test_gridscand_scan.cpp, from the decode tests:
        # depth noise of 15-40 um, so an RMS under 0.1 mm, and nearly every lit pixel decoded.
        assert c["both"] > 0.95 * c["truth_valid"], f"view {view}"
        assert c["rms_mm"] < 0.1, f"view {view}"
        assert c["decoded_only"] == 0, f"view {view}"
        # The pose guess is the stage's: the scene view's camera pose, which the truth carries.
        assert np.allclose(patch.pose.matrix(), truth.pose.matrix(), atol=1e-9)
        assert patch.camera == truth.camera
        points = patch.to_points()
        assert points.shape == (patch.valid_count, 3)
        assert np.array_equal(points[:, 2], patch.depth[patch.valid_mask()])


def test_what_scan_yielded_is_what_the_store_holds(daemon, scanned):
    client = daemon.client()
    listed = client.list(scanned[0].metadata["scan_id"])
    assert [e["id"] for e in listed] == [p.metadata["patch_id"] for p in scanned]
    # The same patch, not the same bytes: the stream sends raw channels on ipc:// and loopback
    # (server.stream_encoding), the store keeps zstd.
    for patch in scanned:
        stored = client.get(patch.metadata["patch_id"])
        assert stored.channels == patch.channels
        for name in ("depth", "confidence", "texture"):
            assert np.array_equal(bits(getattr(stored, name)), bits(getattr(patch, name))), name
        assert stored.metadata == patch.metadata
        assert stored.camera == patch.camera and stored.pose == patch.pose


def test_a_spool_file_reads_as_the_cpp_reader_reads_it_and_get_sends_it_as_stored(
        daemon, scanned, workdir):
    client = daemon.client()
    patch_id = scanned[-1].metadata["patch_id"]
    path = os.path.join(daemon.spool, f"{patch_id:012d}.gsp")
    from_file = gridscan.read_gsp(path)
    dump = os.path.join(workdir, "dump")
    gsp_tool_ok("dump", path, dump)
    assert_equals_dump(from_file, dump)
    with open(path, "rb") as f:
        assert client.get(patch_id).to_bytes() == f.read()
    out = os.path.join(workdir, "copy.gsp")
    client.get(patch_id).save(out)
    with open(path, "rb") as a, open(out, "rb") as b:
        assert a.read() == b.read()


def test_get_gives_u16_depth_and_the_channels_asked_for(daemon, scanned):
    client = daemon.client()
    patch_id = scanned[0].metadata["patch_id"]
    full = client.get(patch_id)
    slim = client.get(patch_id, depth="u16", channels=["depth"])
    assert slim.channels == ["depth"] and slim.confidence is None and slim.texture is None
    assert slim.depth_encoding["dtype"] == "u16"
    valid = full.valid_mask()
    assert np.array_equal(valid, slim.valid_mask())
    d = full.depth[valid].astype(np.float64)
    scale = slim.depth_encoding["scale"]
    error = np.abs(slim.depth[valid].astype(np.float64) - d)
    assert np.all(error <= (scale / 2 + 2**-24 * np.abs(d)) * (1 + 2**-20) + 2**-150)
    assert error.max() > 0, "u16 is lossy: the depth was re-encoded and decoded"
    textured = client.get(patch_id, channels=["depth", "texture"])
    assert textured.channels == ["depth", "texture"]
    assert np.array_equal(bits(textured.texture), bits(full.texture))


def test_a_scan_whose_stream_brings_nothing_still_yields_every_patch(daemon):
    # A stream endpoint where no daemon publishes: scan() learns the end from status and fetches
    # every patch by id from list, the path that covers a subscriber that missed messages.
    client = gridscan.Client(daemon.control, stream=f"ipc://{daemon.sockets}/nobody")
    patches = list(client.scan(views=2))
    assert [p.metadata["view"] for p in patches] == [0, 1]
    listed = client.list(patches[0].metadata["scan_id"])
    assert [e["id"] for e in listed] == [p.metadata["patch_id"] for p in patches]


def test_an_unknown_id_is_not_found(daemon):
    client = daemon.client()
    with pytest.raises(gridscan.ProtocolError) as error:
        client.get(10**9)
    assert error.value.code == "not_found"
    assert error.value.message == f"get: no patch {10**9} in the store"
    with pytest.raises(gridscan.ProtocolError) as error:
        client.delete(10**9)
    assert error.value.code == "not_found"
    assert client.status()["state"] == "idle", "the daemon serves on"


def test_delete_removes_a_patch(daemon):
    client = daemon.client()
    patches = list(client.scan(views=1))
    gridscan.wait_until_idle(client)
    patch_id = patches[0].metadata["patch_id"]
    assert client.delete(patch_id) == patch_id
    assert patch_id not in [e["id"] for e in client.list()]
    with pytest.raises(gridscan.ProtocolError) as error:
        client.get(patch_id)
    assert error.value.code == "not_found"
    assert not os.path.exists(os.path.join(daemon.spool, f"{patch_id:012d}.gsp"))


def test_a_recorded_scan_s_frame_sets_are_fetched_as_stored(daemon, workdir):
    client = daemon.client()
    patches = list(client.scan(views=2, record=True))
    gridscan.wait_until_idle(client)
    assert len(patches) == 2
    for entry in client.list(patches[0].metadata["scan_id"]):
        assert entry["frame_set"] and entry["frame_set_bytes"] > 0
        out = client.get_frames(entry["id"], os.path.join(workdir, f"frames-{entry['id']}"))
        stored = os.path.join(daemon.spool, f"{entry['id']:012d}.frames")
        assert sorted(os.listdir(out)) == sorted(os.listdir(stored))
        for name in os.listdir(stored):
            with open(os.path.join(out, name), "rb") as a, open(os.path.join(stored, name),
                                                              "rb") as b:
                assert a.read() == b.read(), name
        with open(os.path.join(out, "frames.json")) as f:
            meta = json.load(f)["metadata"]
        assert (meta["patch_id"], meta["view"]) == (entry["id"], entry["view"])
        with pytest.raises(gridscan.GridscanError) as error:
            client.get_frames(entry["id"], out)
        assert "exists and is not an empty directory" in str(error.value)
    plain = list(client.scan(views=1))[0].metadata["patch_id"]
    with pytest.raises(gridscan.ProtocolError) as error:
        client.get_frames(plain, os.path.join(workdir, "none"))
    assert error.value.code == "not_found"
    assert not os.path.exists(os.path.join(workdir, "none"))


def test_a_scan_with_its_own_sequence_names_it(daemon):
    client = daemon.client()
    configured = client.devices()["pattern"]
    patches = list(client.scan(views=1, sequence="nt:steps=5;gamma=2.2"))
    gridscan.wait_until_idle(client)
    pattern = patches[0].metadata["pattern"]
    assert pattern.startswith("nt:steps=5;") and pattern != configured
    assert client.list(patches[0].metadata["scan_id"])[0]["pattern"] == pattern
    with pytest.raises(gridscan.ProtocolError) as error:
        client.start_scan(sequence="het:size=800x600")
    assert error.value.code == "bad_argument" and "'sequence'" in error.value.message


def test_bad_arguments_and_a_busy_daemon_get_their_codes(daemon):
    client = daemon.client()
    for call, code in [(lambda: client.get(1, depth="f64"), "bad_argument"),
                       (lambda: client.get(1, channels=["texture"]), "bad_argument"),
                       (lambda: client.request("scan", view=2), "bad_argument"),
                       (lambda: client.request("teleport"), "unknown_command"),
                       (lambda: client.request("scan", record="yes"), "bad_argument"),
                       (lambda: client.get_frames(10**9, "unused"), "not_found")]:
        with pytest.raises(gridscan.ProtocolError) as error:
            call()
        assert error.value.code == code
    scan_id = client.start_scan(views=2)
    with pytest.raises(gridscan.ProtocolError) as error:
        client.start_scan()
    assert error.value.code == "busy"
    gridscan.wait_until_idle(client)
    assert client.status()["last_scan"]["id"] == scan_id


def test_no_reply_within_the_timeout_is_an_error_naming_the_endpoint(daemon):
    endpoint = f"ipc://{daemon.sockets}/nobody-answers"
    client = gridscan.Client(endpoint, timeout=0.2)
    with pytest.raises(gridscan.GridscanError, match=f"^{endpoint}: no reply within 0.2 s"):
        client.status()
    # The next request gets a new socket rather than a REQ socket stuck waiting.
    with pytest.raises(gridscan.GridscanError, match="no reply"):
        client.status()


def test_a_damaged_wire_message_is_refused(daemon, scanned):
    client = daemon.client()
    patch_id = scanned[0].metadata["patch_id"]
    reply, frames = client.request("get", id=patch_id)
    header, payloads = frames[0], frames[1:]
    damaged = bytearray(payloads[0])
    damaged[-1] ^= 1
    with pytest.raises(gridscan.GspError, match='^wire message: channel "depth": checksum'):
        gridscan.decode_patch(header, [bytes(damaged), *payloads[1:]])
    with pytest.raises(gridscan.GspError, match="the header lists 3 channels but 2 were given"):
        gridscan.decode_patch(header, payloads[:2])


def test_a_reordered_spool_file_reads_in_both_readers(daemon, scanned, workdir):
    # Channel order is not enforced (docs/formats.md): texture, confidence, depth reads the same.
    patch_id = scanned[0].metadata["patch_id"]
    with open(os.path.join(daemon.spool, f"{patch_id:012d}.gsp"), "rb") as f:
        header, _, payloads = split(f.read())
    header["channels"].reverse()
    path = os.path.join(workdir, "reversed.gsp")
    with open(path, "wb") as f:
        f.write(join(dumps(header), payloads[::-1]))
    patch = gridscan.read_gsp(path)
    assert patch.channels == ["texture", "confidence", "depth"]
    dump = os.path.join(workdir, "dump")
    gsp_tool_ok("dump", path, dump)
    assert_equals_dump(patch, dump)


def test_a_scan_that_fails_raises_its_error_event(daemon):
    # The protocol takes exposures from 1 us, the simulated camera from 10 us, so the camera
    # refuses the scan's exposure and the scan ends with a device_error.
    client = daemon.client()
    # A first scan, so that the client's subscription has reached the daemon when the failing
    # scan fails: its error event comes at once, and a slow joiner would miss it.
    assert len(list(client.scan(views=1))) == 1
    errors = client.status()["errors"]
    with pytest.raises(gridscan.ScanError) as failed:
        for _ in client.scan(views=1, exposure_us=5):
            pytest.fail("the scan yielded a patch")
    assert failed.value.code == "device_error"
    assert "exposure 5.000000 us is outside 10 .. 10000000 us" in failed.value.message
    gridscan.wait_until_idle(client)
    assert client.status()["errors"] == errors + 1, "the daemon counted it and serves on"


def test_a_failed_scan_whose_stream_brought_nothing_still_raises(daemon):
    client = gridscan.Client(daemon.control, stream=f"ipc://{daemon.sockets}/nobody")
    with pytest.raises(gridscan.ScanError) as failed:
        for _ in client.scan(views=1, exposure_us=5):
            pytest.fail("the scan yielded a patch")
    assert failed.value.code is None, "the status does not say the code"
    assert "exposure 5.000000 us is outside 10 .. 10000000 us" in failed.value.message


def test_curve_keys_reach_a_curve_daemon_and_a_refusal_is_told_at_once(workdir):
    import zmq
    from conftest import Daemon
    server_public, server_secret = zmq.curve_keypair()
    client_public, client_secret = zmq.curve_keypair()
    _, unlisted_secret = zmq.curve_keypair()
    files = {"server.key": server_secret, "server.pub": server_public,
             "clients.keys": b"# admitted\n" + client_public, "me.key": client_secret,
             "unlisted.key": unlisted_secret, "bad.key": b"# a comment\nnot a key"}
    for name, data in files.items():
        with open(os.path.join(workdir, name), "wb") as f:
            f.write(data + b"\n")
    path = lambda name: os.path.join(workdir, name)  # noqa: E731
    os.makedirs(os.path.join(workdir, "daemon"))
    d = Daemon(os.path.join(workdir, "daemon"),
               f'curve_secret_key = "{path("server.key")}"\n'
               f'curve_client_keys = "{path("clients.keys")}"\n')
    try:
        tcp = d.tcp_control()
        keys = gridscan.load_curve_keys(path("server.pub"), path("me.key"))
        assert keys.client_public == client_public
        with gridscan.Client(tcp, curve=keys) as client:
            patches = list(client.scan(views=1))
            assert len(patches) == 1 and patches[0].metadata["view"] == 0
        # The timeout is far longer than the test may take: the refusal comes from the handshake.
        for curve, says in [(None, "give it the daemon's public key and a client key pair"),
                            (gridscan.load_curve_keys(path("server.pub"), path("unlisted.key")),
                             "the daemon refused this client's CURVE key (status 400)")]:
            with gridscan.Client(tcp, timeout=3600, curve=curve) as client:
                with pytest.raises(gridscan.GridscanError) as error:
                    client.status()
            assert str(error.value).startswith(f"{tcp}: refused in the handshake: ")
            assert says in str(error.value)
        with pytest.raises(gridscan.GridscanError) as error:
            gridscan.load_curve_keys(path("server.pub"), path("bad.key"))
        assert str(error.value) == (f'{path("bad.key")}:2: not a CURVE key (40 characters of '
                                    "Z85, as zmq_curve_keypair makes)")
        with pytest.raises(gridscan.GridscanError) as error:
            gridscan.Client(d.control, curve=keys)
        assert "CURVE keys are for tcp:// endpoints" in str(error.value)
    finally:
        d.stop()
