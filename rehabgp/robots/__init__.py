"""Robots: specs, the plugin registry and its checks."""
from rehabgp.robots.registry import (ENTRY_POINT_GROUP, check_robot, load_robot, register, registered_robots,
                                    resolve_robot)
from rehabgp.robots.spec import RobotSpec

__all__ = ["RobotSpec", "ENTRY_POINT_GROUP", "register", "load_robot", "registered_robots", "check_robot",
           "resolve_robot"]
