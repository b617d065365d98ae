#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""rviz with rviz/omav.rviz on a running simulation (force_eval_1 in lockstep: 10.8 N on the force wall for 10 s), under Xvfb: screenshots while
the tool pushes on the whiteboard, and the best of them asserted not blank and showing each display's colour.

The lockstep plant waits for this node (plant_sim's ~lockstep_waits_for names it, rviz_screenshot.test.in): it
starts Xvfb and rviz first and sets ~wired once rviz subscribes to every topic it draws, so the run cannot pass
before rviz is up, however slow the machine. While the tool's true contact force (ground_truth/contact_wrench) is
above 5 N (the push is 10.8 N), the screen is grabbed every ~0.3 s wall, 12 times at most or until the run ends; each grab is scored by
the colours it shows. The best image is kept as
the test's artefact (~image; also the last grab beside it) whatever the verdict.

Colours (rviz/omav.rviz, the nodelets' markers, common/robot_description.cpp), matched by hue / channel ranges
because lit surfaces shade: A0_t points (flat 255,170,0), the surface normal (green arrow, 0.1,0.9,0.1), the planned
trajectory (line 0.2,0.6,1.0), the reference pose (yellow arrow 255,230,0), the tool arm (0.85,0.1,0.6), the wrench
estimate (purple arrow 170,60,255) and the true external wrench (cyan 0,200,200, thinner and longer), both 5-11 N in
contact (rviz draws a force above 3 N, 1.5 N for the truth, with omav.rviz's arrow widths). Purple and cyan are no
axis colour of tf. Each needs well over what tf's small axes (red,
green, blue) could give; the boxes are narrow enough that a screenshot of the robot and tf alone (a rope pull)
matches none of the marker colours.
"""
import os
import subprocess
import sys
import time
import unittest

import rosgraph
import rospy
import rostest
from geometry_msgs.msg import WrenchStamped
from std_msgs.msg import String

try:
    import numpy as np
    from PIL import Image, ImageGrab
except ImportError as e:  # install_deps.sh installs python3-pil and python3-numpy
    sys.exit("rviz_screenshot: %s (scripts/install_deps.sh installs python3-pil)" % e)

NAME = "rviz_screenshot"
RVIZ_TOPICS = ["/surface/markers", "/surface/points", "/planner/markers", "/tof/points",
               "/impedance_controller/reference", "/wrench_estimate", "/tf"]
WALL_LIMIT_S = 240.0  # [s] wall: rviz up, then the run
CONTACT_N = 5.0  # [N] the true contact force from which a grab counts (force_eval_1 pushes 10.8 N)
GRABS = 12  # screenshots in contact, at most


def in_range(img, lo, hi):
    lo = np.array(lo, dtype=np.int16)
    hi = np.array(hi, dtype=np.int16)
    return np.all((img >= lo) & (img <= hi), axis=2)


# name -> (pixel predicate, the least pixels that count as "shown")
def colour_masks(img):
    r, g, b = (img[:, :, i].astype(np.int16) for i in range(3))
    return {
        # unlit, drawn in their exact colours: a narrow box
        "A0_t points (255,170,0)": (in_range(img, (240, 155, 0), (255, 185, 15)), 100),
        "planned trajectory (0.2,0.6,1.0)": (in_range(img, (39, 141, 243), (63, 165, 255)), 30),
        # lit: by hue, shading scales the channels together. tf's axes are pure red, green, blue (two channels 0)
        "surface normal (green 0.1,0.9,0.1)":
            ((g > 100) & (r > 0.05 * g) & (r < 0.2 * g) & (b > 0.05 * g) & (b < 0.2 * g), 150),
        "reference pose (yellow 255,230,0)": ((r > 150) & (g > 0.8 * r) & (g < r) & (b < 0.1 * r), 60),
        "tool arm (0.85,0.1,0.6)": ((r > 110) & (g > 0.05 * r) & (g < 0.2 * r) & (b > 0.55 * r) & (b < 0.85 * r), 100),
        "wrench estimate (purple 170,60,255)":
            ((b > 150) & (r > 0.55 * b) & (r < 0.8 * b) & (g > 0.15 * b) & (g < 0.35 * b), 60),
        "true external wrench (cyan 0,200,200)": ((g > 100) & (b > 100) & (r < 0.1 * g) & (np.abs(g - b) < 0.1 * g), 60),
    }


def score(img):
    counts = {name: int(mask.sum()) for name, (mask, _) in colour_masks(img).items()}
    shown = sum(1 for name, (_, least) in colour_masks(img).items() if counts[name] >= least)
    return shown, counts


class RvizScreenshot(unittest.TestCase):
    def setUp(self):
        self.image_path = rospy.get_param("~image")
        self.rviz_config = rospy.get_param("~rviz_config")
        self.contact = False
        self.done = None
        # The plant's contact force (standard messages only: this node runs before a clean build's devel space is on
        # the cached PYTHONPATH of ctest, so it cannot import omav_inspection.msg)
        rospy.Subscriber("ground_truth/contact_wrench", WrenchStamped, self.on_contact, queue_size=100)
        rospy.Subscriber("experiment/done", String, self.on_done, queue_size=1)
        self.procs = []

    def tearDown(self):
        for p in reversed(self.procs):
            p.terminate()
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()

    def on_contact(self, m):
        f = m.wrench.force
        self.contact = (f.x * f.x + f.y * f.y + f.z * f.z) > CONTACT_N ** 2

    def on_done(self, m):
        self.done = m.data

    def start_display(self):
        read, write = os.pipe()
        xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-screen", "0", "1400x900x24", "-nolisten", "tcp"],
                                pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.procs.append(xvfb)
        os.close(write)
        with os.fdopen(read) as f:
            number = f.readline().strip()
        self.assertTrue(number.isdigit(), "Xvfb did not start (no display number)")
        return ":" + number

    def rviz_subscribed(self):
        _, subscribers, _ = rosgraph.Master(NAME).getSystemState()
        by_topic = {topic: nodes for topic, nodes in subscribers}
        return all("/rviz_screenshot_viewer" in by_topic.get(t, []) for t in RVIZ_TOPICS)

    def test_rviz_shows_the_robot_and_every_marker(self):
        deadline = time.time() + WALL_LIMIT_S
        display = self.start_display()
        env = dict(os.environ, DISPLAY=display, LIBGL_ALWAYS_SOFTWARE="1")
        log = open(self.image_path + ".rviz.log", "w")
        self.procs.append(subprocess.Popen(["rviz", "-d", self.rviz_config, "__name:=rviz_screenshot_viewer"],
                                           env=env, stdout=log, stderr=subprocess.STDOUT))
        while not self.rviz_subscribed():
            self.assertLess(time.time(), deadline, "rviz never subscribed to %s (see %s.rviz.log)"
                            % (RVIZ_TOPICS, self.image_path))
            self.assertIsNone(self.procs[-1].poll(), "rviz exited (see %s.rviz.log)" % self.image_path)
            time.sleep(0.5)
        time.sleep(2.0)  # its first frames
        rospy.set_param("~wired", True)  # the lockstep plant starts the run

        best, best_score, best_counts, last = None, -1, {}, None
        grabs = 0
        while time.time() < deadline and self.done is None and grabs < GRABS:
            if not self.contact:
                time.sleep(0.05)
                continue
            time.sleep(0.3)  # let rviz draw the contact
            img = np.asarray(ImageGrab.grab(xdisplay=display).convert("RGB"))
            grabs += 1
            last = img
            shown, counts = score(img)
            if shown > best_score:
                best, best_score, best_counts = img, shown, counts
        self.assertIsNotNone(best, "no screenshot: the run never pushed %.0f N on the board (done: %s)"
                             % (CONTACT_N, self.done))
        os.makedirs(os.path.dirname(self.image_path), exist_ok=True)
        Image.fromarray(best).save(self.image_path)
        Image.fromarray(last).save(self.image_path.replace(".png", "_last.png"))
        print("rviz_screenshot: %d grabs in contact, best %s: %s" % (grabs, self.image_path, best_counts))

        # Not blank: a rendered scene has many colours and no single one covers nearly all of it.
        flat = best.reshape(-1, 3)
        colours, frequency = np.unique(flat, axis=0, return_counts=True)
        self.assertGreater(len(colours), 500, "%d distinct colours: blank?" % len(colours))
        self.assertLess(frequency.max() / len(flat), 0.9, "one colour covers %.0f %%" % (100 * frequency.max() / len(flat)))
        for name, (mask, least) in colour_masks(best).items():
            self.assertGreaterEqual(int(mask.sum()), least, "%s: %d pixels in the best screenshot %s"
                                    % (name, int(mask.sum()), self.image_path))


if __name__ == "__main__":
    rospy.init_node(NAME)
    rostest.rosrun("omav_inspection", NAME, RvizScreenshot, sys.argv)
