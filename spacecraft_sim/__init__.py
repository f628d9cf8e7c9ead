"""spacecraft_sim: ROS-free physics of the spacecraft attitude simulation.

Nothing in this package imports rclpy; the ROS 2 nodes live in the ``spacecraft_sim_nodes``
package (the ``nodes/`` folder of the repository) and call these models.
"""

__version__ = "0.1.0"
