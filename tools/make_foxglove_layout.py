"""Writes ``foxglove/layout.json``: the Foxglove layout of a run, live (``--foxglove``) or its bag.

    python tools/make_foxglove_layout.py        # rewrites foxglove/layout.json

The layout file is Foxglove's own export format (``configById``, ``layout`` -- the panel mosaic --,
``globalVariables``, ``userNodes``, ``playbackConfig``), for the app's "Import from file...".
Topics: those of ``msgs_doc/`` (the ARRS and the closed-loop scenarios' graphs) plus the bridge's
``/foxglove/body_transform``; a panel whose topic a run lacks stays empty (``/control/dipole`` in
ARRS, the transform in a bag).  Two user scripts derive, per ``/plant/state``, seed 000's 3-1-2
angles (``spacecraft_sim.quaternion.euler312_from_quaternion``) and the spin axis' angle from the
orbit normal (body +y against ``r x v`` of ``/env/orbit``); tests run their formulas with node.js
against the Python ones (``tests/graph/test_foxglove.py``).
"""

from __future__ import annotations

import json
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "foxglove" / "layout.json"
SOURCES = ("residual_magnetic", "eddy_current", "gravity_gradient", "solar_pressure", "aerodynamic",
           "magnetic_actuator")
STATE = "/plant/state"
TRANSFORM = "/foxglove/body_transform"

EULER312 = '''\
// Seed 000's 3-1-2 attitude angles of /plant/state, in degrees: psi about eci Z, phi about the
// first-displaced x, theta about the second-displaced y (the spin axis); as
// spacecraft_sim.quaternion.euler312_from_quaternion (docs/CONVENTIONS.md).
import { Input } from "./types";

export const inputs = ["/plant/state"];
export const output = "/foxglove_script/euler312";

type Output = { psi: number; phi: number; theta: number };

// BEGIN euler312
function euler312(w: number, x: number, y: number, z: number): number[] {
  // q turns body vectors into eci; C = R_y(theta) R_x(phi) R_z(psi) is its transpose
  const deg = 180 / Math.PI;
  const s = Math.max(-1, Math.min(1, 2 * (y * z + w * x)));
  const phi = Math.asin(s);
  const psi = Math.atan2(-2 * (x * y - w * z), 1 - 2 * (x * x + z * z));
  const theta = Math.atan2(-2 * (x * z - w * y), 1 - 2 * (x * x + y * y));
  return [psi * deg, phi * deg, theta * deg];
}
// END euler312

export default function script(event: Input<"/plant/state">): Output {
  const q = event.message.pose.pose.orientation;
  const [psi, phi, theta] = euler312(q.w, q.x, q.y, q.z);
  return { psi, phi, theta };
}
'''

AXIS_ERROR = '''\
// The spin axis (body +y) against the orbit normal (r x v of the latest /env/orbit), in degrees:
// the closed-loop controller's axis error, and the ARRS tilt (7.5 deg at the start).
import { Input } from "./types";

export const inputs = ["/env/orbit", "/plant/state"];
export const output = "/foxglove_script/spin_axis";

type Output = { from_orbit_normal: number };

let normal: number[] | undefined;

// BEGIN axis_error
function orbitNormal(rx: number, ry: number, rz: number, vx: number, vy: number, vz: number): number[] {
  const h = [ry * vz - rz * vy, rz * vx - rx * vz, rx * vy - ry * vx];
  const n = Math.hypot(h[0], h[1], h[2]);
  return [h[0] / n, h[1] / n, h[2] / n];
}
function axisError(w: number, x: number, y: number, z: number, h: number[]): number {
  // body +y in eci: the second column of the quaternion's matrix
  const a = [2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)];
  const c = Math.max(-1, Math.min(1, a[0] * h[0] + a[1] * h[1] + a[2] * h[2]));
  return Math.acos(c) * 180 / Math.PI;
}
// END axis_error

export default function script(event: Input<"/env/orbit"> | Input<"/plant/state">): Output | undefined {
  if (event.topic === "/env/orbit") {
    const p = event.message.pose.pose.position;
    const v = event.message.twist.twist.linear;
    normal = orbitNormal(p.x, p.y, p.z, v.x, v.y, v.z);
    return undefined;
  }
  if (normal === undefined) {
    return undefined;
  }
  const q = event.message.pose.pose.orientation;
  return { from_orbit_normal: axisError(q.w, q.x, q.y, q.z, normal) };
}
'''


def series(value: str, label: str) -> dict:
    return {"value": value, "enabled": True, "timestampMethod": "receiveTime", "label": label}


def plot(title: str, paths: list[tuple[str, str]]) -> dict:
    return {"title": title, "paths": [series(v, lab) for v, lab in paths], "showXAxisLabels": True,
            "showYAxisLabels": True, "showLegend": True, "legendDisplay": "floating",
            "showPlotValuesInLegend": True, "isSynced": True, "xAxisVal": "timestamp", "sidebarDimension": 240}


def split(first, second, direction: str, percent: float = 50.0) -> dict:
    return {"first": first, "second": second, "direction": direction, "splitPercentage": percent}


def layout() -> dict:
    q = f"{STATE}.pose.pose.orientation"
    configs = {
        "3D!body": {
            "followTf": "eci",
            "followMode": "follow-none",
            "scene": {"transforms": {"showLabel": True, "axisScale": 2.0, "labelSize": 0.15}},
            "cameraState": {"distance": 8.0, "perspective": True, "phi": 60.0, "thetaOffset": 45.0,
                            "target": [0, 0, 0], "targetOffset": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
                            "fovy": 45.0, "near": 0.01, "far": 5000.0},
            "transforms": {"frame:eci": {"visible": True}, "frame:body": {"visible": True}},
            "topics": {TRANSFORM: {"visible": True}},
            "layers": {"grid": {"visible": True, "layerId": "foxglove.Grid", "frameId": "eci", "size": 10,
                                "divisions": 10, "lineWidth": 1, "color": "#248eff40", "position": [0, 0, 0],
                                "rotation": [0, 0, 0], "order": 1}},
            "imageMode": {},
        },
        "Plot!quaternion": plot("attitude quaternion (body to eci)", [(f"{q}.{c}", c) for c in "wxyz"]),
        "Plot!euler312": plot("3-1-2 angles, deg (seed 000: psi, phi, theta)",
                              [(f"/foxglove_script/euler312.{a}", a) for a in ("psi", "phi", "theta")]),
        "Plot!axis": plot("spin axis from the orbit normal, deg",
                          [("/foxglove_script/spin_axis.from_orbit_normal", "angle")]),
        "Plot!spin": plot("spin rate (body y), rad/s", [(f"{STATE}.twist.twist.angular.y", "omega_y")]),
        "Plot!rates": plot("transverse body rates, rad/s",
                           [(f"{STATE}.twist.twist.angular.x", "omega_x"),
                            (f"{STATE}.twist.twist.angular.z", "omega_z")]),
        "Plot!torque_spin": plot("torque about the spin axis (body y), N m",
                                 [(f"/torque/{s}.wrench.torque.y", s) for s in SOURCES]),
        "Plot!torque_transverse": plot("transverse torques (body x, z), N m",
                                       [(f"/torque/{s}.wrench.torque.{a}", f"{s} {a}") for s in SOURCES
                                        for a in "xz"]),
        "Plot!field": plot("magnetic field (eci), T",
                           [(f"/env/magnetic_field.magnetic_field.{a}", f"B{a}") for a in "xyz"]),
        "Plot!dipole": plot("dipole (body), A m^2: commanded and applied",
                            [(f"/control/dipole.vector.{a}", f"command {a}") for a in "xyz"]
                            + [(f"/actuator/dipole.vector.{a}", f"applied {a}") for a in "xyz"]),
    }
    attitude = split("3D!body", split("Plot!quaternion", split("Plot!euler312", "Plot!axis", "column"),
                                      "column", 33), "column", 40)
    motion = split(split("Plot!spin", "Plot!rates", "column"),
                   split("Plot!torque_spin", "Plot!torque_transverse", "column"), "column")
    fields = split("Plot!field", "Plot!dipole", "column")
    mosaic = split(attitude, split(motion, fields, "row", 60), "row", 35)
    return {
        "configById": configs,
        "globalVariables": {},
        "userNodes": {
            "spacecraft-sim-euler312": {"name": "euler312", "sourceCode": EULER312},
            "spacecraft-sim-spin-axis": {"name": "spin_axis", "sourceCode": AXIS_ERROR},
        },
        "playbackConfig": {"speed": 1},
        "layout": mosaic,
    }


def main() -> None:
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps(layout(), indent=2) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
