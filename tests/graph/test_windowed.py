"""The windowed exchange in the graph (plant.exchange: stages): the recorded run is the plain loop's
to the bit, in both layouts; its per-sample topics do not change with the window; nothing sent is lost."""

from __future__ import annotations

import numpy as np
import pytest

from spacecraft_sim import scenario as sc
from spacecraft_sim.simulate import simulate

from .conftest import cli, read_bag, recorded_states, short_scenario

CHEAP = {"eddy_current": None, "gravity_gradient": None, "residual_magnetic": None}


def _windowed(tmp_path, window: str, duration: str = "60 s", name: str = "w", **extra):
    path = short_scenario(tmp_path, duration, step=window, plant__exchange="stages", **extra)
    d = sc.load(path).raw
    d["torques"] = {k: v for k, v in d["torques"].items() if k in CHEAP}
    out = tmp_path / f"{name}.yaml"
    import yaml

    out.write_text(yaml.safe_dump(d))
    return out


@pytest.mark.ros
@pytest.mark.parametrize("layout", ["single", "multi"])
def test_windowed_bag_is_the_plain_loop_to_the_bit(tmp_path, layout):
    path = _windowed(tmp_path, "10 s")
    bag = tmp_path / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--layout", layout, "--no-progress")
    assert res.returncode == 0, res.stdout + res.stderr
    assert "MISMATCH" not in res.stdout and "(written from the windows)" in res.stdout
    data = read_bag(bag)
    ref = simulate(sc.load(path))
    t, q, w = recorded_states(data)
    assert list(t) == [k * 100_000_000 for k in range(601)]  # every integration step, t_0 .. t_N
    assert np.array_equal(q, ref.q) and np.array_equal(w, ref.omega)
    for source in CHEAP:
        tau = np.array([[m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z]
                        for _, m in data[f"/torque/{source}"]])
        assert np.array_equal(tau, ref.torques[source]), source
    b = np.array([[m.magnetic_field.x, m.magnetic_field.y, m.magnetic_field.z] for _, m in data["/env/magnetic_field"]])
    assert b.shape == (601, 3) and np.all(np.linalg.norm(b, axis=1) > 1e-5)
    # the windows themselves are in the bag: 6 windows of 10 s and the final zero-step one
    assert len(data["/plant/trajectory"]) == 7 and len(data["/env/stages"]) == 7


@pytest.mark.ros
def test_recorded_values_do_not_change_with_the_window(tmp_path):
    runs = {}
    for window, windows in (("1 s", "all"), ("30 s", "none")):
        path = _windowed(tmp_path, window, name=window.split()[0], recorder__record_step="0.5 s",
                         recorder__windows=windows)
        bag = tmp_path / f"bag{window.split()[0]}"
        res = cli("run", str(path), "--bag", str(bag), "--no-progress")
        assert res.returncode == 0, res.stdout + res.stderr
        data = read_bag(bag)
        assert ("/plant/stages" in data) == (windows == "all")  # recorder.windows: none leaves them out
        runs[window] = recorded_states(data)
    (t1, q1, w1), (t30, q30, w30) = runs["1 s"], runs["30 s"]
    assert list(t1) == list(t30) == [k * 500_000_000 for k in range(121)]  # the record step
    assert np.max(np.abs(q1 - q30)) < 1e-13 and np.max(np.abs(w1 - w30)) < 1e-15


@pytest.mark.ros
@pytest.mark.parametrize("layout", ["single", "multi"])
def test_windowed_closed_loop_is_the_plain_loop_to_the_bit(tmp_path, layout):
    """The spinner's magnetic control on the windowed exchange (a window is one 0.5 s control step):
    sensors sample each converged window, the controller commands, the actuator holds the command in
    effect over its window -- the recorded run equals the windowed plain loop to the bit."""
    import yaml

    from .conftest import ROOT

    d = yaml.safe_load((ROOT / "scenarios" / "spinner_magnetic_control.yaml").read_text())
    d["duration"] = "120 s"
    d.setdefault("plant", {})["exchange"] = "stages"
    path = tmp_path / "spinner.yaml"
    path.write_text(yaml.safe_dump(d))
    bag = tmp_path / "bag"
    res = cli("run", str(path), "--bag", str(bag), "--layout", layout, "--no-progress")
    assert res.returncode == 0, res.stdout + res.stderr
    assert "MISMATCH" not in res.stdout
    data = read_bag(bag)
    ref = simulate(sc.load(path))
    _t, q, w = recorded_states(data)
    assert len(q) == 481 and np.array_equal(q, ref.q) and np.array_equal(w, ref.omega)
    vec = lambda msgs: np.array([[m.vector.x, m.vector.y, m.vector.z] for _, m in msgs])  # noqa: E731
    assert np.array_equal(vec(data["/control/dipole"]), ref.commands)
    assert np.array_equal(vec(data["/actuator/dipole"]), ref.dipoles)
    assert np.any(ref.dipoles != 0.0)  # the loop is closed: the coils act
    tau = np.array([[m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z]
                    for _, m in data["/torque/magnetic_actuator"]])
    assert np.array_equal(tau, ref.torques["magnetic_actuator"])
