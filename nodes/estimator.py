"""Attitude estimator node (issue 12, seed 000): the mappers' transit events in, the estimated
attitude and rates with covariance out.

It subscribes to ``/sensors/star_mapper`` and ``/sensors/sun_mapper`` (one ``PointCloud2`` row per
transit, an empty message closing each window: ``msgs_doc/topics/transits.md``), hands the transits
to the library's EKF in time order (:class:`spacecraft_sim.determination.stream.TransitStream`:
star identification against the catalogue, update) and publishes ``/estimator/attitude``
(``nav_msgs/Odometry``, ``msgs_doc/topics/estimator.md``) after every transit used, stamped at the
filter's grid time, and once at the run's end.  A transit it cannot identify is logged, not used.
It never reads the true star id the mapper rows carry.

Parameters: ``scenario_text`` (the runner passes it; or ``scenario``, a path): the filter's model,
prior and mapper settings come from its ``estimator:`` and ``sensors:`` sections; ``mappers``: the
mapper sensors whose end marks release transits.
"""

from __future__ import annotations

import sys
from typing import Any

from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from sensor_msgs.msg import PointCloud2

from spacecraft_sim import contract
from spacecraft_sim.determination.stream import TransitStream, build_filter, odometry_covariances
from spacecraft_sim.scenario import load, loads

from .common import DATA_QOS, SimNode, set_quat, set_stamp, set_vec, stamp_ns
from .main import run_node
from .sensor_node import TRANSIT

DEFAULTS: dict[str, Any] = {"scenario": "", "scenario_text": "", "mappers": ["star_mapper", "sun_mapper"]}


def transit_rows(msg: Any) -> list[tuple[float, int, int, float]]:
    """The ``(time, slit, star id, magnitude)`` rows of a mapper's ``PointCloud2``."""
    data = bytes(msg.data)
    return [TRANSIT.unpack_from(data, i * TRANSIT.size) for i in range(int(msg.width))]


class EstimatorNode(SimNode):
    def __init__(self, **kwargs: Any):
        super().__init__("estimator", DEFAULTS, **kwargs)
        text = self.param("scenario_text")
        scenario = loads(text) if text else load(self.param("scenario"))
        mappers = tuple(m for m in self.param("mappers") if m)
        self.stream = TransitStream(build_filter(scenario), mappers, scenario.end_ns)
        self.unused = 0
        for m in mappers:
            self.create_subscription(PointCloud2, contract.sensor(m), lambda msg, m=m: self.on_transits(m, msg),
                                     DATA_QOS)
        # last: the plant starts once this publisher is seen (wait_for_publishers), i.e. once this
        # node is built and listening
        self.pub = self.create_publisher(Odometry, contract.ESTIMATE, DATA_QOS)

    def _watch_for_the_end(self) -> None:
        """The end of the run: not before the transits are all reduced (the last end mark)."""
        if self.stream.finished and self.pub.wait_for_all_acked(Duration(seconds=0)):
            super()._watch_for_the_end()
        elif self.count_publishers(contract.CLOCK):
            self._clock_seen = True

    def on_transits(self, mapper: str, msg: Any) -> None:
        if self.stream.finished:
            return
        if msg.width == 0:  # the end of one of the mapper's windows
            n_log = len(self.stream.log)
            for out in self.stream.end_mark(mapper, stamp_ns(msg.header.stamp)):
                self.send(self.pub, self.message(out))
            for obs, _true, res in self.stream.log[n_log:]:
                if res.star_id is None:
                    self.unused += 1
                    self.get_logger().info(f"{obs.sensor} transit at t = {obs.time:.6f} s not used: {res.status}")
            return
        for row in transit_rows(msg):
            self.stream.transit(mapper, row)

    @staticmethod
    def message(out: Any) -> Odometry:
        msg = Odometry()
        set_stamp(msg.header.stamp, out.stamp_ns)
        msg.header.frame_id, msg.child_frame_id = contract.ECI, contract.BODY
        set_quat(msg.pose.pose.orientation, out.q)
        set_vec(msg.twist.twist.angular, out.omega)
        pose, twist = odometry_covariances(out.q, out.covariance)
        msg.pose.covariance = [float(x) for x in pose.ravel()]
        msg.twist.covariance = [float(x) for x in twist.ravel()]
        return msg


def main(args: list[str] | None = None) -> int:
    return run_node(EstimatorNode, args)


if __name__ == "__main__":
    sys.exit(main())
