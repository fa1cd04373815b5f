"""The simulator bridge's world, robot and control period, for the nodes that simulate or plan on them without ROS
(training's validation and evaluation, the evaluator, the baseline)."""

from __future__ import annotations

from typing import Optional, Tuple

import rospy

from rl_slam.sim.robot import RobotModel, get_robot
from rl_slam.sim.world import World, load_world


class BridgeWorld:
    """Called, the world, robot and control period of sim_bridge_node's parameters (sim_bridge/world, robot,
    control_period; the bridge's defaults where it sets none), loaded again only when they change, as the bridge's
    ~load_world does. An unknown world raises WorldError (a ValueError), and the next call tries again."""

    def __init__(self) -> None:
        self._loaded: Optional[Tuple[Tuple[str, str, float], Tuple[World, RobotModel, float]]] = None

    def __call__(self) -> Tuple[World, RobotModel, float]:
        names = (rospy.get_param("sim_bridge/world", "Env-1"), rospy.get_param("sim_bridge/robot", "rosbot"),
                 float(rospy.get_param("sim_bridge/control_period", 0.1)))
        if self._loaded is None or self._loaded[0] != names:
            self._loaded = names, (load_world(names[0]), get_robot(names[1]), names[2])
        return self._loaded[1]
