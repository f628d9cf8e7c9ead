"""The windowed exchange's messages: ``std_msgs/Float64MultiArray`` in one documented layout.

``msgs_doc/topics/windows.md`` is the contract.  Every window message carries, in its first
``layout.data_offset = 4`` elements, ``[t0 sec, t0 nanosec, pass, steps]`` (the window's start as an
exact integer pair, the corrector pass it answers, the window's integration steps), then a
row-major ``rows x columns`` table; ``layout.dim[0]`` is ``rows``, ``layout.dim[1]``'s label lists
the columns.
"""

from __future__ import annotations

from array import array
from dataclasses import dataclass

import numpy as np
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

# The tables' columns are defined beside the physics that fills them: spacecraft_sim.window
# (STAGE_COLUMNS, TORQUE_COLUMNS, ENV_COLUMNS).

HEADER = 4
@dataclass(frozen=True)
class Window:
    t0_ns: int
    pass_index: int
    steps: int
    rows: np.ndarray


def pack(t0_ns: int, pass_index: int, steps: int, rows: np.ndarray, columns: tuple[str, ...]) -> Float64MultiArray:
    rows = np.ascontiguousarray(rows, dtype=np.float64)
    n, c = rows.shape
    if c != len(columns):
        raise ValueError(f"{c} columns, expected {len(columns)}")
    sec, nsec = divmod(int(t0_ns), 1_000_000_000)
    msg = Float64MultiArray()
    msg.layout.dim = [
        MultiArrayDimension(label="rows", size=n, stride=n * c),
        MultiArrayDimension(label=",".join(columns), size=c, stride=c),
    ]
    msg.layout.data_offset = HEADER
    data = array("d", (float(sec), float(nsec), float(pass_index), float(steps)))
    data.frombytes(rows.tobytes())
    msg.data = data
    return msg


def unpack(msg: Float64MultiArray) -> Window:
    data = np.frombuffer(msg.data, dtype=np.float64)
    off = int(msg.layout.data_offset)
    if off != HEADER or len(msg.layout.dim) != 2:
        raise ValueError("not a window message (msgs_doc/topics/windows.md): data_offset 4 and two dims expected")
    n, c = int(msg.layout.dim[0].size), int(msg.layout.dim[1].size)
    sec, nsec, pass_index, steps = data[:HEADER]
    return Window(int(sec) * 1_000_000_000 + int(nsec), int(pass_index), int(steps),
                  data[off:off + n * c].reshape(n, c))


