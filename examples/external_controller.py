"""A controller written from msgs_doc/ alone: spin-speed hold by magnetic torquing.

Start the graph without our controller, then this node with the run's configuration and in the
run's ROS domain, both of which the run prints on stderr (msgs_doc/README.md, "Configuration of an
external node"):

    spacecraft-sim run scenarios/spinner_magnetic_control.yaml --controller external &
    # stderr:  export ROS_DOMAIN_ID=... (eval it)   and   ... --ros-args --params-file /tmp/.../external_controller.yaml
    python examples/external_controller.py --ros-args --params-file /tmp/.../external_controller.yaml

It uses only what msgs_doc/ documents: /sensors/magnetometer (sensor_msgs/MagneticField, body, T)
and /sensors/gyro (sensor_msgs/Imu angular_velocity, body, rad/s) stamped t_k, and publishes
/control/dipole (geometry_msgs/Vector3Stamped, body, A m^2) stamped t_k for every step, in step
order; QoS reliable, transient local, depth 200.  The law: the spin axis is body +y; the spin
error e = w_y - w0 asks for the torque T = -(I_a / tau) e along +y, made with the least-norm
transverse dipole m = T (B x s) / |B x s|^2, clipped to max_dipole per axis.  From the run's
params file it reads step_ns, end_ns, nominal_spin_rate, max_dipole, inertia and spin_axis_body;
time_constant (s) is its own.  It commands every step up to end_ns and exits by itself when the
run is over: neither /clock nor /recorder/progress has a publisher any more (the end-of-run signal).
"""

import sys

import numpy as np
import rclpy
from geometry_msgs.msg import Vector3Stamped
from rclpy.node import Node
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
from sensor_msgs.msg import Imu, MagneticField

QOS = QoSProfile(depth=200, reliability=QoSReliabilityPolicy.RELIABLE, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)


def stamp_ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class SpinHoldController(Node):
    def __init__(self):
        super().__init__("external_controller")
        p = {name: self.declare_parameter(name, default).value for name, default in (
            ("nominal_spin_rate", 1.0471975511965976), ("inertia", [6.4, 0.0, 0.0, 0.0, 8.0, 0.0, 0.0, 0.0, 6.4]),
            ("spin_axis_body", [0.0, 1.0, 0.0]), ("time_constant", 1500.0), ("max_dipole", 10.0),
            ("step_ns", 500_000_000), ("end_ns", -1))}
        self.w0, self.tau, self.limit = p["nominal_spin_rate"], p["time_constant"], p["max_dipole"]
        self.axis = np.array(p["spin_axis_body"], dtype=float)
        self.ia = float(self.axis @ np.reshape(p["inertia"], (3, 3)) @ self.axis)
        self.step_ns, self.end_ns = p["step_ns"], p["end_ns"]
        self.pub = self.create_publisher(Vector3Stamped, "/control/dipole", QOS)
        self.field, self.rate = {}, {}
        self.next_ns = 0
        self.done = False
        self.clock_seen = False
        self.create_subscription(MagneticField, "/sensors/magnetometer", self.on_field, QOS)
        self.create_subscription(Imu, "/sensors/gyro", self.on_gyro, QOS)
        self.create_timer(0.5, self.watch_for_the_end)

    def watch_for_the_end(self):
        """The end-of-run signal: /clock had a publisher, and neither it nor /recorder/progress has
        one any more (the plant and the recorder have exited)."""
        if self.count_publishers("/clock") or self.count_publishers("/recorder/progress"):
            self.clock_seen = self.clock_seen or bool(self.count_publishers("/clock"))
        elif self.clock_seen:
            self.done = True

    def on_field(self, msg):
        b = msg.magnetic_field
        self.field[stamp_ns(msg.header.stamp)] = np.array([b.x, b.y, b.z])
        self.step()

    def on_gyro(self, msg):
        w = msg.angular_velocity
        self.rate[stamp_ns(msg.header.stamp)] = np.array([w.x, w.y, w.z])
        self.step()

    def step(self):
        while self.next_ns in self.field and self.next_ns in self.rate and not 0 <= self.end_ns < self.next_ns:
            b, w = self.field.pop(self.next_ns), self.rate.pop(self.next_ns)
            torque = -(self.ia / self.tau) * (w @ self.axis - self.w0)
            bxs = np.cross(b, self.axis)
            m = torque * bxs / max(bxs @ bxs, 1e-30)
            m = np.clip(m, -self.limit, self.limit)
            out = Vector3Stamped()
            out.header.stamp.sec, out.header.stamp.nanosec = divmod(self.next_ns, 1_000_000_000)
            out.header.frame_id = "body"
            out.vector.x, out.vector.y, out.vector.z = (float(v) for v in m)
            self.pub.publish(out)
            self.next_ns += self.step_ns


def main():
    rclpy.init(args=sys.argv)
    node = SpinHoldController()
    try:
        while rclpy.ok() and not node.done:
            rclpy.spin_once(node, timeout_sec=0.1)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
