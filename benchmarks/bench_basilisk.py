"""Benchmark: Basilisk on an ARRS-like rigid spinner, for the ratio printed by bench_arrs.py.

    python benchmarks/bench_basilisk.py [--duration 2700] [--step 0.1] [--repeat 3]

Needs Basilisk (``pip install "bsk>=2.12"``; measured with bsk 2.12.1 from PyPI).  The case: a
rigid body, inertia diag(54.2, 65.0, 54.2) slug ft^2, spinning 3 rpm about body +y, the spin axis
tilted 7.5 deg off the orbit normal toward -along-track (as scenarios/arrs.yaml); circular 500 km
orbit, i = 97.38 deg, RAAN 45 deg, argument of latitude 187 deg; one Basilisk task at the step
(0.1 s), integrated by ``svIntegratorRK4`` (one RK4 step per task step).  Three variants:

* torque-free: only the point-mass Earth (the sanity check and Basilisk's floor);
* gravity gradient: ``GravityGradientEffector`` on that Earth;
* gravity gradient + a residual body dipole of 0.070106 A m^2 on each axis (the paper's
  5.170856e-6 ft-lb/G) in ``magneticFieldCenteredDipole`` (g10 only, -30084 nT: IGRF at the
  ARRS epoch 1975-09, a = 6371.2 km; no tilt, so the field needs no Earth rotation), the m x B
  torque applied by ``MtbEffector`` from constant ``MTBCmdMsg`` / ``MTBArrayConfigMsg`` payloads
  (three bars along the body axes, no saturation).  Everything runs in Basilisk's C++ task loop;
  no Python runs per step, and no message is recorded.

What could not be used, and why: SPICE (``createSpiceInterface``), ``magneticFieldWMM`` and any
other module reading Basilisk's supportData (fetched by pooch from GitHub at first use) -- this
machine reaches only package registries.  So Earth is ``gravBodyFactory().createEarth()`` with no
ephemeris (fixed at the origin, mu set to 3.986004418e14) and the field is the centred dipole, whose
planet-fixed frame is then the inertial frame.  The field message is written once per task step
(zero-order hold over the RK4 substeps, read by MtbEffector at each substep); the gravity gradient
is evaluated at every substep.

Times: ``setup_s`` is building the simulation and ``InitializeSimulation``; ``wall_s`` is
``ExecuteSimulation`` alone (the best of ``--repeat`` runs in the table); importing Basilisk
(~1.5 s, once) is in neither.  The check columns: the final spin rate (3 rpm: the torques are too
small to change it in 45 min) and the angle the angular momentum turned in inertial space (0
torque-free, ~0.02 deg in 45 min with the torques).
Checked against an independent numpy RK4 of the same equations (field held over each step): the
final body rates agree to 1e-14 rad/s after 300 s in all three variants.
"""

from __future__ import annotations

import argparse
import sys
import time
from importlib.metadata import version
from typing import Any

import numpy as np

try:
    from Basilisk.architecture import messaging
    from Basilisk.simulation import (
        GravityGradientEffector,
        MtbEffector,
        magneticFieldCenteredDipole,
        spacecraft,
        svIntegrators,
    )
    from Basilisk.utilities import RigidBodyKinematics, SimulationBaseClass, macros, simIncludeGravBody
except ImportError as exc:
    _BASILISK_MISSING: ImportError | None = exc
else:
    _BASILISK_MISSING = None

SLUG_FT2 = 1.3558179483  # kg m^2
INERTIA = np.diag([54.2, 65.0, 54.2]) * SLUG_FT2
SPIN_RATE = 3.0 * 2.0 * np.pi / 60.0  # rad/s about body +y
TILT = np.radians(7.5)  # spin axis from the orbit normal, toward -along-track
MU_EARTH = 3.986004418e14
R_EARTH = 6378137.0
ALTITUDE = 500e3
INCLINATION, RAAN, ARG_LATITUDE = np.radians([97.38, 45.0, 187.0])
DIPOLE = 0.070106  # A m^2 on each body axis
G10 = -30084e-9  # T, IGRF axial dipole at 1975-09
IGRF_RADIUS = 6371.2e3
VARIANTS = {"torque-free": (False, False), "gravity gradient": (True, False),
            "gravity gradient + dipole": (True, True)}


def _initial_state() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity (m, m/s, inertial) and [BN]: body +y near the orbit normal."""
    r = R_EARTH + ALTITUDE
    cu, su, ci, si, co, so = (np.cos(ARG_LATITUDE), np.sin(ARG_LATITUDE), np.cos(INCLINATION),
                              np.sin(INCLINATION), np.cos(RAAN), np.sin(RAAN))
    r_hat = np.array([co * cu - so * su * ci, so * cu + co * su * ci, su * si])
    normal = np.array([so * si, -co * si, ci])
    along = np.cross(normal, r_hat)
    y_b = np.cos(TILT) * normal - np.sin(TILT) * along
    z_b = np.cross(r_hat, y_b)
    z_b /= np.linalg.norm(z_b)
    x_b = np.cross(y_b, z_b)
    return r * r_hat, np.sqrt(MU_EARTH / r) * along, np.array([x_b, y_b, z_b])


def run_basilisk(duration_s: float = 2700.0, step_s: float = 0.1, dipole: bool = True,
                 gravity_gradient: bool = True) -> dict[str, Any]:
    """Run the spinner in Basilisk; time ``ExecuteSimulation`` alone (``wall_s``).

    Returns wall and setup time, steps, steps/s, real-time factor, the final body rate (rad/s),
    MRP ``sigma_BN``, spin rate (rpm) and the angular momentum's turn in inertial space (deg).
    """
    if _BASILISK_MISSING is not None:
        raise ImportError('Basilisk is not installed: pip install "bsk>=2.12"') from _BASILISK_MISSING
    t_setup = time.perf_counter()
    sim = SimulationBaseClass.SimBaseClass()
    sim.CreateNewProcess("dyn").addTask(sim.CreateNewTask("task", macros.sec2nano(step_s)))

    r_n, v_n, bn = _initial_state()
    sc = spacecraft.Spacecraft()
    sc.ModelTag = "arrs"
    sc.hub.mHub = 100.0  # kg; no effect on the attitude
    sc.hub.IHubPntBc_B = INERTIA.tolist()
    sc.hub.r_CN_NInit = r_n.tolist()
    sc.hub.v_CN_NInit = v_n.tolist()
    sc.hub.sigma_BNInit = RigidBodyKinematics.C2MRP(bn).tolist()
    sc.hub.omega_BN_BInit = [0.0, SPIN_RATE, 0.0]
    integrator = svIntegrators.svIntegratorRK4(sc)
    sc.setIntegrator(integrator)

    grav = simIncludeGravBody.gravBodyFactory()
    earth = grav.createEarth()
    earth.isCentralBody = True
    earth.mu = MU_EARTH
    grav.addBodiesTo(sc)
    sim.AddModelToTask("task", sc, 10)

    # Basilisk keeps raw pointers to the modules and messages: the locals keep them alive to the end.
    if gravity_gradient:
        gg = GravityGradientEffector.GravityGradientEffector()
        gg.ModelTag = "gravityGradient"
        gg.addPlanetName(earth.planetName)
        sc.addDynamicEffector(gg)
        sim.AddModelToTask("task", gg, 5)
    if dipole:
        field = magneticFieldCenteredDipole.MagneticFieldCenteredDipole()
        field.ModelTag = "centredDipole"
        field.g10, field.g11, field.h11 = G10, 0.0, 0.0
        field.planetRadius = IGRF_RADIUS
        field.addSpacecraftToModel(sc.scStateOutMsg)
        sim.AddModelToTask("task", field, 20)  # before the spacecraft: B at the step's start
        config = messaging.MTBArrayConfigMsgPayload()
        config.numMTB = 3
        config.GtMatrix_B = np.eye(3).ravel().tolist()
        config.maxMtbDipoles = [1e3] * 3
        command = messaging.MTBCmdMsgPayload()
        command.mtbDipoleCmds = [DIPOLE] * 3
        config_msg = messaging.MTBArrayConfigMsg().write(config)
        command_msg = messaging.MTBCmdMsg().write(command)
        mtb = MtbEffector.MtbEffector()
        mtb.ModelTag = "residualDipole"
        mtb.mtbParamsInMsg.subscribeTo(config_msg)
        mtb.mtbCmdInMsg.subscribeTo(command_msg)
        mtb.magInMsg.subscribeTo(field.envOutMsgs[0])
        sc.addDynamicEffector(mtb)
        sim.AddModelToTask("task", mtb, 5)

    sim.InitializeSimulation()
    sim.ConfigureStopTime(macros.sec2nano(duration_s))
    setup_s = time.perf_counter() - t_setup
    t0 = time.perf_counter()
    sim.ExecuteSimulation()
    wall_s = time.perf_counter() - t0

    stop_s = sim.TotalSim.CurrentNanos * 1e-9
    if abs(stop_s - duration_s) > 0.5 * step_s:
        raise RuntimeError(f"Basilisk stopped at {stop_s} s, not {duration_s} s")
    state = sc.scStateOutMsg.read()
    sigma, omega = np.array(state.sigma_BN), np.array(state.omega_BN_B)
    h0 = bn.T @ INERTIA @ np.array([0.0, SPIN_RATE, 0.0])  # angular momentum, inertial
    h1 = RigidBodyKinematics.MRP2C(sigma).T @ INERTIA @ omega
    cos_turn = h0 @ h1 / np.linalg.norm(h0) / np.linalg.norm(h1)
    steps = round(duration_s / step_s)
    return {
        "basilisk_version": version("bsk"), "wall_s": wall_s, "setup_s": setup_s, "steps": steps,
        "steps_per_s": steps / wall_s, "real_time_factor": duration_s / wall_s,
        "final_omega_body": omega.tolist(), "final_sigma_BN": sigma.tolist(),
        "final_spin_rpm": float(np.linalg.norm(omega) * 60.0 / (2.0 * np.pi)),
        "momentum_turn_deg": float(np.degrees(np.arccos(np.clip(cos_turn, -1.0, 1.0)))),
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=2700.0, help="simulated seconds (default 2700)")
    ap.add_argument("--step", type=float, default=0.1, help="task and RK4 step, s (default 0.1)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per variant, the fastest shown (default 3)")
    args = ap.parse_args()
    if _BASILISK_MISSING is not None:
        print('Basilisk is not installed: pip install "bsk>=2.12"', file=sys.stderr)
        return 1
    print(f"Basilisk {version('bsk')}, ARRS-like spinner, {args.duration:g} s simulated, "
          f"RK4 step {args.step:g} s, best of {args.repeat}")
    print(f"{'variant':<26} {'setup s':>8} {'wall s':>8} {'steps/s':>9} {'RT factor':>10} "
          f"{'spin rpm':>9} {'H turn deg':>11}")
    for name, (gravity_gradient, dipole) in VARIANTS.items():
        runs = [run_basilisk(args.duration, args.step, dipole=dipole, gravity_gradient=gravity_gradient)
                for _ in range(max(1, args.repeat))]
        res = min(runs, key=lambda r: r["wall_s"])
        print(f"{name:<26} {res['setup_s']:>8.3f} {res['wall_s']:>8.3f} {res['steps_per_s']:>9.0f} "
              f"{res['real_time_factor']:>9.0f}x {res['final_spin_rpm']:>9.6f} "
              f"{res['momentum_turn_deg']:>11.5f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
