"""ROS 2 for the terrain rover (docs/ros2.md), through the ``planlearn[ros]`` extra: PyPI's ROS wheels, no ROS
installation.

- :func:`run_over_ros`: one run of any controller on a field, the simulated rover and the controller's node in two
  processes over DDS, lockstep (decision for decision ``terrain evaluate``'s run) or real time; a :class:`RosRun`,
  optionally an MCAP bag. :func:`spin_sim` and :func:`spin_drive` run one node each (``planlearn ros sim|drive``).
- The nodes: :class:`SimNode` (:class:`SimConfig`), the MuJoCo rover as a ROS 2 robot; :class:`DriveNode`
  (:class:`DriveConfig`), a controller on ``cmd_vel`` behind the :class:`Deadman` (:class:`SafetyLimits`), for a real
  rover with a depth camera (:class:`CameraMount`) and a skid-steer drive (:class:`SkidSteer`); :class:`Topics`.
- What a controller reads of a robot: :class:`SensedRover`, put in the state of each :class:`Sensed` reading.
- Bags: :class:`BagRecorder`, :func:`read_bag`, :func:`replay`.

The ROS modules (rclpy, the message packages, mcap) are imported when a node, a conversion or a bag needs them, so
``import planlearn.ros`` works without them; those then raise ``MissingDependencyError`` saying what to install.
The names load on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from planlearn._lazy import lazy_face

if TYPE_CHECKING:
    from planlearn.ros.bag import BagRecorder, read_bag, replay
    from planlearn.ros.depth import CameraMount
    from planlearn.ros.drive_node import DriveConfig, DriveNode
    from planlearn.ros.kinematics import SkidSteer
    from planlearn.ros.run import RosRun, run_over_ros, spin_drive, spin_sim
    from planlearn.ros.safety import Deadman, SafetyLimits
    from planlearn.ros.sensed import Sensed, SensedRover
    from planlearn.ros.sim_node import SimConfig, SimNode
    from planlearn.ros.topics import Topics

_EXPORTS = {
    "BagRecorder": "planlearn.ros.bag",
    "read_bag": "planlearn.ros.bag",
    "replay": "planlearn.ros.bag",
    "CameraMount": "planlearn.ros.depth",
    "DriveConfig": "planlearn.ros.drive_node",
    "DriveNode": "planlearn.ros.drive_node",
    "SkidSteer": "planlearn.ros.kinematics",
    "RosRun": "planlearn.ros.run",
    "run_over_ros": "planlearn.ros.run",
    "spin_drive": "planlearn.ros.run",
    "spin_sim": "planlearn.ros.run",
    "Deadman": "planlearn.ros.safety",
    "SafetyLimits": "planlearn.ros.safety",
    "Sensed": "planlearn.ros.sensed",
    "SensedRover": "planlearn.ros.sensed",
    "SimConfig": "planlearn.ros.sim_node",
    "SimNode": "planlearn.ros.sim_node",
    "Topics": "planlearn.ros.topics",
}
__getattr__, __dir__ = lazy_face(__name__, _EXPORTS)
__all__ = [
    "BagRecorder",
    "CameraMount",
    "Deadman",
    "DriveConfig",
    "DriveNode",
    "RosRun",
    "SafetyLimits",
    "Sensed",
    "SensedRover",
    "SimConfig",
    "SimNode",
    "SkidSteer",
    "Topics",
    "read_bag",
    "replay",
    "run_over_ros",
    "spin_drive",
    "spin_sim",
]
