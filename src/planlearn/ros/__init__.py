"""ROS 2 for the terrain rover (issue 26): its data as ROS messages, through the ``planlearn[ros]`` extra.

- ``messages``: pure conversions between the rover's data and ROS 2 messages — range-imager points and
  ``sensor_msgs/PointCloud2``, a pose and ``nav_msgs/Odometry``, attitude and ``sensor_msgs/Imu``, the eight
  actions and ``geometry_msgs/Twist`` — with the quaternion and skid-steer arithmetic they rest on.

Nothing here starts a node. The ROS message packages are imported only when a conversion needs one, so this
package imports without the extra; a conversion then raises ``MissingDependencyError`` naming it.
"""
