#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""scripts/force_eval.py on made-up results whose answers are known by construction: a wall force well below the
filter's cut-off (so the filtered sensor is the force itself), an estimate that is the force plus a tare plus a
known error, an onboard pose offset from the truth by known amounts. Also: a run whose mission did not finish,
and a sensor that does not cover the window, are refused (exit 1) rather than evaluated."""
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import yaml

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "force_eval.py")
STEPS = [(10.0, "dwell"), (15.0, "approach"), (18.0, "contact"), (22.0, "dwell"), (32.0, "retreat"),
         (35.0, "dwell"), (40.0, "done")]
ERROR_N = np.array([0.3, -0.2, 0.1])     # [N] the estimate's constant error (on the wall, world axes)
TARE_N = np.array([1.5, -2.0, -3.0])     # [N] base_link: the planner's tare, also in the estimate
HOVER_WOBBLE_N = 0.2                     # [N] amplitude of a 1 Hz wobble on fx in the hover before the approach
POSITION_OFFSET_M = np.array([0.01, -0.02, 0.005])
YAW_OFFSET_RAD = 0.02


def wall_force(t):
    """[N] world x: a smooth push (0.1 Hz, well below the 5 Hz cut-off) between 18 and 32 s."""
    inside = (t > 18.0) & (t < 32.0)
    return np.where(inside, 5.0 * (1.0 - np.cos(2.0 * math.pi * (t - 18.0) / 14.0)), 0.0)


def write(directory, name, steps=STEPS, sensor_from_s=0.0, yaw_offset_rad=0.0):
    t = np.arange(0.0, 45.0, 0.004)
    force = np.stack([wall_force(t), np.zeros_like(t), np.zeros_like(t)], axis=-1)
    hover = (t >= 5.0) & (t <= 15.0)
    wobble = np.where(hover, HOVER_WOBBLE_N * np.sin(2.0 * math.pi * t), 0.0)
    # level, yaw 0: base_link = world. The estimate is the external force on the vehicle, -(wall force), plus the
    # tare and minus the error (so that -(estimate - tare) = wall force + error).
    estimate = -force + TARE_N - ERROR_N
    estimate[:, 0] += wobble
    columns = {"t": t, "x": 0.2 + 0.0 * t, "y": 0.0 * t, "z": 1.2 + 0.0 * t, "qw": 1.0 + 0.0 * t, "qx": 0.0 * t,
               "qy": 0.0 * t, "qz": 0.0 * t, "est_fx": estimate[:, 0], "est_fy": estimate[:, 1],
               "est_fz": estimate[:, 2]}
    np.savetxt(os.path.join(directory, name + ".csv"), np.stack(list(columns.values()), axis=-1), delimiter=",",
               header=",".join(columns), comments="")
    onboard = np.stack([t, 0.2 + POSITION_OFFSET_M[0] + 0.0 * t, POSITION_OFFSET_M[1] + 0.0 * t,
                        1.2 + POSITION_OFFSET_M[2] + 0.0 * t, math.cos(yaw_offset_rad / 2) + 0.0 * t, 0.0 * t,
                        0.0 * t, math.sin(yaw_offset_rad / 2) + 0.0 * t], axis=-1)
    np.savetxt(os.path.join(directory, name + "_onboard.csv"), onboard, delimiter=",", header="t,x,y,z,qw,qx,qy,qz",
               comments="")
    ts = np.arange(sensor_from_s, 45.0, 1.0 / 800.0)
    sensor = np.stack([ts, wall_force(ts), 0.0 * ts, 0.0 * ts], axis=-1)
    np.savetxt(os.path.join(directory, name + "_force_sensor.csv"), sensor, delimiter=",", header="t,fx,fy,fz",
               comments="")
    results = {"experiment": name, "estimator": "paper",
               "mission": {"final_step": "done", "done": 1, "steps": [{"t_s": s, "step": n} for s, n in steps]},
               "tares": [{"t_s": 20.0, "apply_from_s": 20.1, "bias": [float(v) for v in TARE_N] + [0.0, 0.0, 0.0]}]}
    with open(os.path.join(directory, name + ".yaml"), "w") as f:
        yaml.safe_dump(results, f)


class ForceEval(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="omav_force_eval_")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def run_script(self, name):
        return subprocess.run([sys.executable, SCRIPT, self.dir, name], capture_output=True, text=True)

    def test_known_answers(self):
        write(self.dir, "run")
        out = self.run_script("run")
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        with open(os.path.join(self.dir, "run.yaml")) as f:
            e = yaml.safe_load(f)["force_eval"]
        # The error on fx: the constant 0.3 N, and the 0.2 N wobble over the 5 s of the window's first hover
        # (10..15 s of 10..40 s): sqrt(0.3^2 + (0.2^2 / 2) (5 / 30)) = 0.3109 N.
        expected_fx = math.sqrt(0.3 ** 2 + (HOVER_WOBBLE_N ** 2 / 2.0) * (5.0 / 30.0))
        self.assertAlmostEqual(e["rmse_n"][0], expected_fx, delta=0.01)
        self.assertAlmostEqual(e["rmse_n"][1], 0.2, delta=0.01)
        self.assertAlmostEqual(e["rmse_n"][2], 0.1, delta=0.01)
        # untared: the tare stays in the error, |tare - error| per axis in world (level: base_link = world)
        self.assertAlmostEqual(e["untared_rmse_n"][1], abs(-2.0 - (-0.2)), delta=0.02)
        self.assertAlmostEqual(e["untared_rmse_n"][2], abs(-3.0 - 0.1), delta=0.02)
        # the hover before the approach: the 1 Hz wobble's std on fx, none on fy and fz
        self.assertAlmostEqual(e["hover_std_n"][0], HOVER_WOBBLE_N / math.sqrt(2.0), delta=0.005)
        self.assertAlmostEqual(e["hover_std_n"][1], 0.0, delta=1e-9)
        # the hold: the second half of the dwell in contact (27..32 s), the force's mean there plus the error
        t = np.arange(27.0, 32.0, 0.004)
        self.assertAlmostEqual(e["hold_sensor_n"][0], float(np.mean(wall_force(t))), delta=0.05)
        self.assertAlmostEqual(e["hold_estimate_n"][0] - e["hold_sensor_n"][0], 0.3, delta=0.02)
        for i in range(3):
            self.assertAlmostEqual(e["pose_rmse_m"][i], abs(POSITION_OFFSET_M[i]), delta=1e-6)
        self.assertEqual(e["window_s"], [10.0, 40.0])
        self.assertIn("1.62", out.stdout)  # the paper's figure is printed beside ours

    def test_onboard_attitude_error(self):
        # The vehicle believes it is yawed by 0.02 rad: the pose RMSE says so, and the estimate is rotated with the
        # attitude the vehicle believes, so 0.02 of the push appears on y_W.
        write(self.dir, "run", yaw_offset_rad=YAW_OFFSET_RAD)
        out = self.run_script("run")
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        with open(os.path.join(self.dir, "run.yaml")) as f:
            e = yaml.safe_load(f)["force_eval"]
        self.assertAlmostEqual(e["pose_rmse_rad"][2], YAW_OFFSET_RAD, delta=1e-6)
        self.assertAlmostEqual(e["pose_rmse_rad"][0], 0.0, delta=1e-9)
        self.assertAlmostEqual(e["hold_estimate_n"][1] - e["hold_sensor_n"][1],
                               -0.2 + math.sin(YAW_OFFSET_RAD) * (e["hold_sensor_n"][0] + 0.3), delta=0.01)

    def test_unfinished_mission_is_refused(self):
        write(self.dir, "run", steps=STEPS[:-1])
        out = self.run_script("run")
        self.assertNotEqual(out.returncode, 0)
        self.assertIn("did not finish", out.stdout + out.stderr)
        with open(os.path.join(self.dir, "run.yaml")) as f:
            self.assertNotIn("force_eval", yaml.safe_load(f))  # nothing written

    def test_sensor_not_covering_the_window_is_refused(self):
        write(self.dir, "run", sensor_from_s=12.0)
        out = self.run_script("run")
        self.assertNotEqual(out.returncode, 0)
        self.assertIn("the sensor covers", out.stdout + out.stderr)


if __name__ == "__main__":
    unittest.main()
