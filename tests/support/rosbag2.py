"""rosbag2's offered QoS profile as the independent library rosbags writes it (not the package's code)."""

from __future__ import annotations

from typing import Any

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2.metadata import dump_qos_v9

INFINITE = QosTime(9223372036, 854775807)
"""RMW_DURATION_INFINITE."""


def rosbags_v9_profile(depth: int = 10) -> dict[str, Any]:
    """rosbags' ``dump_qos_v9`` of a keep-last, reliable, transient-local, automatic-liveliness profile
    with infinite durations: a bag's ``offered_qos_profiles`` entry, keys in metadata order."""
    qos = Qos(QosHistory.KEEP_LAST, depth, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL, INFINITE,
              INFINITE, QosLiveliness.AUTOMATIC, INFINITE, avoid_ros_namespace_conventions=False)
    return dict(dump_qos_v9([qos])[0])
