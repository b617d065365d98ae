#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The robot_description of a launch file: runs the package's robot_description executable
(tools/robot_description.cpp: the URDF from vehicle.yaml and the arm) with the same arguments. Debian's ROS has no
rosrun, and a launch file's command= finds only paths, so this script finds the built executable as rosrun would.

If the executable refuses the vehicle (its reason on stderr), this prints a URDF of base_link alone that carries the
reason as a comment, and exits 0: the robot model is for rviz only, and a failing command would stop roslaunch
before any nodelet starts, where each flight nodelet refuses the same file itself, names the field and stays inert
(the fault suite's fault_invalid_params_at_load).

Usage: robot_description.py <vehicle.yaml> [<arm_pitch_deg>]
       robot_description.py <vehicle.yaml> --experiment <name or path> <experiments_dir>
"""
import subprocess
import sys
from xml.sax.saxutils import escape

import roslib.packages

found = roslib.packages.find_node("omav_inspection", "robot_description")
if not found:
    sys.exit("robot_description.py: the robot_description executable is not built (make build)")
run = subprocess.run([found[0]] + sys.argv[1:], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
if run.returncode == 0:
    sys.stdout.write(run.stdout)
    sys.exit(0)
reason = run.stderr.strip() or "exit status %d" % run.returncode
sys.stderr.write("%s\nrobot_description.py: the robot model is base_link alone\n" % reason)
sys.stdout.write('<?xml version="1.0"?>\n<!-- refused: %s -->\n<robot name="omav">\n  <link name="base_link"/>\n'
                 '</robot>\n' % escape(reason.replace("--", "- -")))
