"""The live view (``spacecraft-sim run ... --foxglove PORT``, msgs_doc/foxglove.md): a WebSocket
client speaking the Foxglove protocol gets the running graph's ``/plant/state`` with the bag's
schema, byte for byte and value for value what the bag holds at the same stamps; the layout
names only topics the graph has; its 3-1-2 user script agrees with ``spacecraft_sim.quaternion``.

Every wait has a deadline and says what it waited for."""

from __future__ import annotations

import asyncio
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from .conftest import ROOT, cli, read_bag, short_scenario, time_offset_ns

LAYOUT = ROOT / "foxglove" / "layout.json"
TRANSFORM_TOPIC = "/foxglove/body_transform"
SUBPROTOCOL = "foxglove.sdk.v1"  # what the SDK's server (foxglove-sdk 0.30) accepts
PERIOD_S = 1.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def _watch(port: int, proc: subprocess.Popen, topics: list[str], deadline: float) -> tuple[dict, dict]:
    """Connect (retrying until the server is up), wait for the advertisement of ``topics``,
    subscribe, and collect binary message data (op 0x01) until the run's process ends."""
    from websockets.asyncio.client import connect
    from websockets.exceptions import ConnectionClosed

    ws = None
    while ws is None:
        if time.monotonic() > deadline or proc.poll() is not None:
            why = proc.stderr.read() if proc.poll() is not None else ""
            raise AssertionError(f"no Foxglove server on ws://127.0.0.1:{port} before the deadline "
                                 f"(run exit code {proc.poll()}) {why}")
        try:
            ws = await connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], max_size=None, open_timeout=5)
        except OSError:
            await asyncio.sleep(0.1)
    assert ws.subprotocol == SUBPROTOCOL
    channels: dict[str, dict] = {}
    received: dict[str, list[tuple[int, bytes]]] = {t: [] for t in topics}
    subscriptions: dict[int, str] = {}
    try:
        while set(topics) - set(channels):
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError(f"advertised only {sorted(channels)}, waiting for {topics}")
            msg = await asyncio.wait_for(ws.recv(), left)
            if isinstance(msg, str):
                op = json.loads(msg)
                if op["op"] == "advertise":
                    channels.update({c["topic"]: c for c in op["channels"]})
        for sub_id, topic in enumerate(topics, start=1):
            subscriptions[sub_id] = topic
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": channels[t]["id"]} for i, t in subscriptions.items()]}))
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise AssertionError(f"the run did not end before the deadline; received "
                                     f"{ {t: len(v) for t, v in received.items()} }")
            try:
                msg = await asyncio.wait_for(ws.recv(), min(left, 1.0))
            except TimeoutError:
                if proc.poll() is not None:
                    break
                continue
            except ConnectionClosed:
                break  # the run ended: the server stopped
            if isinstance(msg, bytes) and msg[0] == 0x01:  # message data: op, u32 subscription, u64 log time
                sub_id = int.from_bytes(msg[1:5], "little")
                log_time = int.from_bytes(msg[5:13], "little")
                received[subscriptions[sub_id]].append((log_time, msg[13:]))
    finally:
        await ws.close()
    return channels, received


def _bag_raw(bag: Path, topic: str) -> dict[int, bytes]:
    """``log_time -> CDR bytes`` of one topic of the bag's MCAP."""
    from mcap.reader import make_reader

    (path,) = bag.glob("*.mcap")
    with path.open("rb") as f:
        return {m.log_time: bytes(m.data) for _s, c, m in make_reader(f).iter_messages(topics=[topic])}


def _decode_transform(channel: dict, payload: bytes):
    """The bridge's ``foxglove.FrameTransform`` (protobuf), decoded from its advertised schema."""
    pytest.importorskip("google.protobuf")
    import base64

    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(channel["schema"]))
    pool = descriptor_pool.DescriptorPool()
    for fd in fds.file:
        pool.Add(fd)
    cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(channel["schemaName"]))
    return cls.FromString(payload)


@pytest.mark.ros
@pytest.mark.parametrize("exchange, layout", [
    ("stages", "single"), ("held", "single"),
    # the bridge as a process of its own: ~25 s of process start-ups on a loaded 2-core machine
    pytest.param("stages", "multi", marks=[pytest.mark.slow, pytest.mark.skipif(
        os.environ.get("SCSIM_FULL") != "1", reason="SCSIM_FULL=1 runs the multi layout too")]),
])
def test_live_plant_state_equals_the_bag(tmp_path, exchange, layout):
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message

    from spacecraft_sim.bag.msgdefs import message_definition

    if exchange == "stages":  # ARRS's own exchange, windows of 10 s
        scenario = short_scenario(tmp_path, "60 s", plant__exchange="stages", step="10 s")
    else:
        scenario = short_scenario(tmp_path, "60 s", step="0.5 s")  # the per-step exchange, 0.5 s steps
    port, bag = _free_port(), tmp_path / "bag"
    args = [sys.executable, "-m", "spacecraft_sim_nodes.cli", "run", str(scenario), "--bag", str(bag),
            "--no-progress", "--layout", layout, "--foxglove", str(port), "--foxglove-period", str(PERIOD_S)]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        channels, received = asyncio.run(_watch(port, proc, ["/plant/state", TRANSFORM_TOPIC],
                                                time.monotonic() + 150))
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=10)
    assert proc.returncode == 0, f"run failed ({proc.returncode}):\n{out}\n{err}"
    assert f"ws://localhost:{port}" in err

    state = channels["/plant/state"]
    assert (state["encoding"], state["schemaEncoding"], state["schemaName"]) == ("cdr", "ros2msg",
                                                                                 "nav_msgs/msg/Odometry")
    assert state["schema"] == message_definition("nav_msgs/msg/Odometry")  # the bag's schema text

    live = dict(received["/plant/state"])
    stamps = sorted(live)
    # 61 samples are sent (every 1 s of 60 s); a best-effort view may miss some, never most
    assert len(stamps) >= 30, f"only {len(stamps)} live /plant/state samples"
    buckets = [t // round(PERIOD_S * 1e9) for t in stamps]
    assert len(set(buckets)) == len(buckets), "more than one live sample in a period"
    bag_raw = _bag_raw(bag, "/plant/state")
    missing = [t for t in stamps if t not in bag_raw]
    assert not missing, f"live stamps not in the bag: {missing[:5]}"
    assert all(live[t] == bag_raw[t] for t in stamps), "live CDR bytes differ from the bag's"

    offset = time_offset_ns(bag)  # log times, live and in the bag, are UTC: the epoch's Unix time + the stamp
    bag_msgs = {ts + offset: m for ts, m in read_bag(bag)["/plant/state"]}  # decoded by rosbags from the bag's schema
    for t in stamps:
        m = deserialize_message(live[t], Odometry)  # decoded by rclpy from the live bytes
        b = bag_msgs[t]
        assert m.header.stamp.sec * 10**9 + m.header.stamp.nanosec == t - offset
        got = [m.pose.pose.orientation.w, m.pose.pose.orientation.x, m.pose.pose.orientation.y,
               m.pose.pose.orientation.z, m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z]
        want = [b.pose.pose.orientation.w, b.pose.pose.orientation.x, b.pose.pose.orientation.y,
                b.pose.pose.orientation.z, b.twist.twist.angular.x, b.twist.twist.angular.y, b.twist.twist.angular.z]
        assert got == want, f"t = {t * 1e-9} s: live {got} != bag {want}"
    assert abs(bag_msgs[stamps[0]].twist.twist.angular.y - 0.1 * np.pi) < 1e-3  # 3 rpm about body y

    # The transform eci -> body carries the same attitude at the same stamps
    transforms = received[TRANSFORM_TOPIC]
    assert len(transforms) >= 30, f"only {len(transforms)} live transforms"
    tf_channel = channels[TRANSFORM_TOPIC]
    assert (tf_channel["encoding"], tf_channel["schemaName"]) == ("protobuf", "foxglove.FrameTransform")
    for log_time, payload in transforms:
        tf = _decode_transform(tf_channel, payload)
        assert (tf.parent_frame_id, tf.child_frame_id) == ("eci", "body")
        assert tf.timestamp.seconds * 10**9 + tf.timestamp.nanos == log_time
        b = bag_msgs[log_time].pose.pose.orientation
        assert (tf.rotation.w, tf.rotation.x, tf.rotation.y, tf.rotation.z) == (b.w, b.x, b.y, b.z)
        assert (tf.translation.x, tf.translation.y, tf.translation.z) == (0.0, 0.0, 0.0)


@pytest.mark.ros
def test_a_port_in_use_is_refused_before_anything_starts(tmp_path):
    scenario = short_scenario(tmp_path, "1 s")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        r = cli("run", str(scenario), "--bag", str(tmp_path / "bag"), "--foxglove", str(port), timeout=60)
    assert r.returncode == 2, r.stderr
    assert f"--foxglove {port}: the port is in use" in r.stderr
    assert not (tmp_path / "bag").exists()


# --- the layout -------------------------------------------------------------------------------------


def _layout() -> dict:
    return json.loads(LAYOUT.read_text())


def _topics_named(layout: dict) -> set[str]:
    """Every topic a panel or user script of the layout reads (message paths ``/topic.field``,
    3D topic settings, script inputs)."""
    text = json.dumps(layout["configById"])
    named = set(re.findall(r'"(/[A-Za-z0-9_/]+?)(?:\.|\{|")', text))
    for script in layout.get("userNodes", {}).values():
        inputs = re.search(r"export const inputs = \[(.*?)\]", script["sourceCode"], re.DOTALL)
        named |= set(re.findall(r'"(/[A-Za-z0-9_/]+)"', inputs.group(1)))
    return named


def test_the_layout_names_only_topics_the_graph_has():
    from spacecraft_sim.scenario import load
    from spacecraft_sim_nodes.graph import derived_topics, recorded_topics

    layout = _layout()
    panels = layout["configById"]

    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])

    assert sorted(leaves(layout["layout"])) == sorted(panels), "the mosaic and configById disagree"
    outputs = {re.search(r'export const output = "([^"]+)"', s["sourceCode"]).group(1)
               for s in layout.get("userNodes", {}).values()}
    arrs, closed_loop = (load(ROOT / "scenarios" / n) for n in ("arrs.yaml", "spinner_magnetic_control.yaml"))
    graph_topics = {TRANSFORM_TOPIC} | outputs
    for sc in (arrs, closed_loop):
        graph_topics |= set(recorded_topics(sc)) | set(derived_topics(sc))
    named = _topics_named(layout)
    assert named - graph_topics == set(), f"the layout names topics no graph has: {sorted(named - graph_topics)}"
    # what a user wants first is all there
    for topic in ("/plant/state", "/env/magnetic_field", "/control/dipole", "/actuator/dipole", TRANSFORM_TOPIC,
                  *(f"/torque/{s}" for s in arrs.torques)):
        assert topic in named, f"{topic} is not in the layout"
    spin = [p for p in panels.values() for s in p.get("paths", [])
            if s["value"] == "/plant/state.twist.twist.angular.y"]
    assert spin, "no spin-rate plot"


def _run_script_block(marker: str, call: str, cases: list) -> np.ndarray:
    """The block ``// BEGIN marker`` ... ``// END marker`` of the layout's user scripts, with its
    TypeScript annotations stripped (nothing else), run by node.js on ``cases``."""
    node = shutil.which("node")
    if node is None:
        pytest.skip("node.js not installed")
    (script,) = [s["sourceCode"] for s in _layout()["userNodes"].values() if f"// BEGIN {marker}" in s["sourceCode"]]
    body = re.search(rf"// BEGIN {marker}\n(.*?)// END {marker}", script, re.DOTALL).group(1)
    js = re.sub(r":\s*number(\[\])?", "", body)
    prog = f"{js}\nconst cases = {json.dumps(cases)};\nconsole.log(JSON.stringify(cases.map(c => {call})));\n"
    out = subprocess.run([node, "-e", prog], check=False, capture_output=True, text=True, timeout=30)
    assert out.returncode == 0, out.stderr
    return np.array(json.loads(out.stdout))


def test_the_layout_s_312_angles_are_the_project_s():
    """The user script's 3-1-2 angles against ``euler312_from_quaternion``."""
    from spacecraft_sim.quaternion import euler312_from_quaternion, normalize

    rng = np.random.default_rng(3)
    qs = [normalize(q) for q in rng.normal(size=(200, 4))] + [np.array([1.0, 0, 0, 0])]
    got = _run_script_block("euler312", "euler312(c[0], c[1], c[2], c[3])", [list(map(float, q)) for q in qs])
    want = np.degrees([euler312_from_quaternion(q) for q in qs])
    assert np.max(np.abs(got - want)) < 5e-13  # degrees; measured: 2.8e-14


def test_the_layout_s_spin_axis_error_is_the_angle_to_the_orbit_normal():
    """The user script's spin-axis angle against body +y turned into eci and ``r x v``."""
    from spacecraft_sim.quaternion import normalize, rotate

    rng = np.random.default_rng(4)
    cases, want = [], []
    for _ in range(200):
        q, r, v = normalize(rng.normal(size=4)), rng.normal(size=3) * 7e6, rng.normal(size=3) * 7e3
        h = np.cross(r, v)
        axis = rotate(q, [0.0, 1.0, 0.0])
        want.append(np.degrees(np.arccos(np.clip(axis @ h / np.linalg.norm(h), -1, 1))))
        cases.append([*map(float, q), *map(float, r), *map(float, v)])
    got = _run_script_block("axis_error", "axisError(c[0], c[1], c[2], c[3], orbitNormal(...c.slice(4)))", cases)
    assert np.max(np.abs(got - np.array(want))) < 5e-12  # degrees; measured: 2.5e-13
