"""A controller written from msgs_doc/ alone: spin-speed hold by magnetic torquing.

Start the graph without our controller, then this node, in the same ROS domain:

    spacecraft-sim run scenarios/spinner_magnetic_control.yaml --controller external --domain-id 150 &
    ROS_DOMAIN_ID=150 ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST python examples/external_controller.py

It uses only what msgs_doc/ documents: /sensors/magnetometer (sensor_msgs/MagneticField, body, T)
and /sensors/gyro (sensor_msgs/Imu angular_velocity, body, rad/s) stamped t_k, and publishes
/control/dipole (geometry_msgs/Vector3Stamped, body, A m^2) stamped t_k for every step, in step
order; QoS reliable, transient local, depth 200.  The law: the spin axis is body +y; the spin
error e = w_y - w0 asks for the torque T = -(I_a / tau) e along +y, made with the least-norm
transverse dipole m = T (B x s) / |B x s|^2, clipped to max_dipole per axis.  It needs no rclpy
parameters beyond these: nominal_spin_rate (rad/s), axial_inertia (kg m^2), time_constant (s),
max_dipole (A m^2), step_ns (the exchange step).
"""

import sys

import numpy as np
import rclpy
from geometry_msgs.msg import Vector3Stamped
from rclpy.node import Node
from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
from sensor_msgs.msg import Imu, MagneticField

QOS = QoSProfile(depth=200, reliability=QoSReliabilityPolicy.RELIABLE, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
SPIN_AXIS = np.array([0.0, 1.0, 0.0])


def stamp_ns(stamp):
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class SpinHoldController(Node):
    def __init__(self):
        super().__init__("external_controller")
        self.w0 = self.declare_parameter("nominal_spin_rate", 1.0471975511965976).value
        self.ia = self.declare_parameter("axial_inertia", 8.0).value
        self.tau = self.declare_parameter("time_constant", 1500.0).value
        self.limit = self.declare_parameter("max_dipole", 10.0).value
        self.step_ns = self.declare_parameter("step_ns", 500_000_000).value
        self.pub = self.create_publisher(Vector3Stamped, "/control/dipole", QOS)
        self.field, self.rate = {}, {}
        self.next_ns = 0
        self.create_subscription(MagneticField, "/sensors/magnetometer", self.on_field, QOS)
        self.create_subscription(Imu, "/sensors/gyro", self.on_gyro, QOS)

    def on_field(self, msg):
        b = msg.magnetic_field
        self.field[stamp_ns(msg.header.stamp)] = np.array([b.x, b.y, b.z])
        self.step()

    def on_gyro(self, msg):
        w = msg.angular_velocity
        self.rate[stamp_ns(msg.header.stamp)] = np.array([w.x, w.y, w.z])
        self.step()

    def step(self):
        while self.next_ns in self.field and self.next_ns in self.rate:
            b, w = self.field.pop(self.next_ns), self.rate.pop(self.next_ns)
            torque = -(self.ia / self.tau) * (w @ SPIN_AXIS - self.w0)
            bxs = np.cross(b, SPIN_AXIS)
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
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
