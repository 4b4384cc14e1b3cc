"""ROS 2 for the terrain rover: its data as ROS messages, and what keeps it safe, through the ``planlearn[ros]`` extra.

- ``messages``: pure conversions between the rover's data and ROS 2 messages — range-imager points and
  ``sensor_msgs/PointCloud2``, a pose and ``nav_msgs/Odometry``, attitude and ``sensor_msgs/Imu``, the eight
  actions and ``geometry_msgs/Twist`` — with the quaternion and skid-steer arithmetic they rest on (``kinematics``).
- ``safety``: the deadman every velocity command passes — zero when an input is stale, the rover tilts past its flip
  limit, an e-stop is held, or the node shuts down; no decision acted on from old data. No ROS needed.

Nothing here starts a node. The ROS message packages are imported only when a conversion needs one, so this
package imports without the extra; a conversion then raises ``MissingDependencyError`` naming it.
"""
