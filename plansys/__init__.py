"""plansys: PDDL planning and acting for robots, without ROS."""

__version__ = "0.1.0"
