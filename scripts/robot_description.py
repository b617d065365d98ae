#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The robot_description of a launch file: runs the package's robot_description executable
(tools/robot_description.cpp: the URDF from vehicle.yaml and the arm) with the same arguments. Debian's ROS has no
rosrun, and a launch file's command= finds only paths, so this script finds the built executable as rosrun would.

Usage: robot_description.py <vehicle.yaml> [<arm_pitch_deg>]
       robot_description.py <vehicle.yaml> --experiment <name or path> <experiments_dir>
"""
import os
import sys

import roslib.packages

found = roslib.packages.find_node("omav_inspection", "robot_description")
if not found:
    sys.exit("robot_description.py: the robot_description executable is not built (make build)")
os.execv(found[0], [found[0]] + sys.argv[1:])
