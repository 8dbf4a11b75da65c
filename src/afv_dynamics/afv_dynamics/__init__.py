"""AFV ride dynamics: the 14-dof vehicle-occupant model and its ROS 2 node."""
