"""The ``multi`` runner learns what each child sent, the plant's stepping time and its final state
from the status file each child writes as it stops (``main.write_status``), not from the child's
log: a child whose log lines are garbled (or absent) still gets its counts reported.  DDS-free."""

from __future__ import annotations

import inspect
import json
from types import SimpleNamespace

from spacecraft_sim_nodes import main, runner


def _node(name, sent, **extra):
    return SimpleNamespace(get_name=lambda: name, sent=sent, **extra)


def test_the_runner_reports_the_status_files_not_the_logs(tmp_path):
    statuses = tmp_path / "status"
    statuses.mkdir()
    plant = _node("plant", {"/clock": 201, "/plant/state": 201}, wall_start=10.0, wall_end=12.5,
                  physics=lambda: {"t": 20.0, "q": [1.0, 0.0, 0.0, 0.0], "omega": [0.0, 0.5, 0.0]})
    torque = _node("torque_gravity_gradient", {"/torque/gravity_gradient": 201})
    recorder = _node("recorder", {"/recorder/progress": 7})
    for node in (plant, torque, recorder):
        main.write_status(main.node_status(node, None), str(statuses / f"{node.get_name()}.json"))
    # What the same children printed, mangled: a runner reading these would get other numbers or none.
    (tmp_path / "plant.log").write_text('sent: {"/clock": 3, "/plant/st\nstepping: 99.0\nphysics: {"t": 1')
    (tmp_path / "torque_gravity_gradient.log").write_text("sent: {'/torque/gravity_gradient': 5}\n")
    (tmp_path / "recorder.log").write_text("")

    sent, stepping, physics = runner._child_reports(statuses, ["plant", "torque_gravity_gradient", "recorder"])
    assert sent == {"/clock": 201, "/plant/state": 201, "/torque/gravity_gradient": 201}  # not the recorder's
    assert stepping == 2.5
    assert physics == {"t": 20.0, "q": [1.0, 0.0, 0.0, 0.0], "omega": [0.0, 0.5, 0.0]}
    assert runner._child_reports(statuses, ["environment"])[0] == {}  # a child that wrote nothing (killed)


def test_a_failed_child_names_its_error_in_its_status(tmp_path):
    path = tmp_path / "plant.json"
    main.write_status(main.node_status(_node("plant", {}), "plant: start-up timed out"), str(path))
    assert runner._error(tmp_path, "plant") == "plant: start-up timed out"
    assert json.loads(path.read_text())["outcome"] == "failed"
    main.write_status(main.node_status(_node("plant", {}), "signal 2"), str(path))
    assert json.loads(path.read_text())["outcome"] == "stopped" and runner._error(tmp_path, "plant") == ""


def test_a_status_is_written_whole_by_a_rename(tmp_path, monkeypatch):
    """Atomic: the JSON goes to a temporary file beside the status, which is then renamed over it;
    without the environment variable (a node started by hand) nothing is written."""
    path = tmp_path / "x.json"
    path.write_text("old")
    renames = []
    real = main.os.replace
    monkeypatch.setattr(main.os, "replace", lambda a, b: (renames.append((a, b, open(a).read())), real(a, b)))
    main.write_status({"sent": {"/a": 1}}, str(path))
    assert len(renames) == 1 and renames[0][1] == str(path) and json.loads(renames[0][2]) == {"sent": {"/a": 1}}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.json"]
    monkeypatch.delenv(main.STATUS_ENV, raising=False)
    main.write_status({"sent": {}})  # no path, no variable: nothing, no error


def test_the_runner_does_not_read_the_human_log_lines():
    source = inspect.getsource(runner)
    for line in ('"sent: "', '"stepping: "', '"physics: "', '"error: "'):
        assert line not in source, f"the runner parses the log's {line} lines again"
