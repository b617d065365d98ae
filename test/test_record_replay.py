#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""A flight recorded and replayed (launch/record.launch, launch/replay.launch, scripts/replay_diff.py).

One lockstep closed-loop run (experiment.launch record:=true) to a bag, then replay.launch twice on it, at rate 1
and at rate 5. Asserted:
  - the bag holds the documented topic set, and every sample of the run: the 250 Hz topics without a gap in their
    stamps, and every wrench estimate the experiment recorder saw, with its values;
  - the replayed wrench estimator (fed from the bag on separate connections) reproduces every recorded estimate,
    stamp by stamp, within 1e-9 N;
  - the two replays are identical (tolerance 0), although their messages arrived at other times and orders;
  - replay_diff.py fails a bag that differs and refuses unusable input.
And one realtime flight at the whiteboard (sim.launch mode:=realtime record_tof:=true, stopped after 8 s of wall
time), replayed with surface:=true: the surface estimates (one per recorded cloud) are reproduced exactly. Its
wrench estimates are not asserted: in flight, a sample whose wrench_applied is late goes on without it at the next
odometry (a restart, `missing_applied`), which depends on that run's arrival times; the replay pairs it.

    test_record_replay.py <port>    (its own ROS master on that port: plain roslaunch runs, not a rostest)
"""
import csv
import io
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import rosbag

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import replay_diff  # noqa: E402

EXPERIMENT = "estimator_step"  # 16 s of sim time, external estimation, a 10 N step pull
PERIOD_NS = 4000000            # the chain's 250 Hz
CHAIN = ["/odometry", "/wrench_applied", "/command/actuators", "/wrench_estimate", "/command/wrench",
         "/ground_truth/odometry", "/ground_truth/external_wrench", "/ground_truth/model_error_wrench"]
DOCUMENTED = CHAIN + ["/tf", "/tf_static", "/diagnostics", "/diagnostics_agg", "/command/pose", "/contact_state",
                      "/ground_truth/contact_wrench", "/ground_truth/disturbance"]
SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts")


def roslaunch(port, args, log_path):
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%s" % port)
    with open(log_path, "w") as log:
        return subprocess.call(["roslaunch", "-p", port, "omav_inspection"] + args, env=env, stdout=log,
                               stderr=subprocess.STDOUT, timeout=600)


def remove_run_dir(path):
    """A class's temporary directory goes, unless KEEP is set (then it is printed, to look at its bags and logs)."""
    if os.environ.get("KEEP"):
        print("kept %s" % path)
    else:
        shutil.rmtree(path)


class RecordReplay(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="omav_test_record_replay_")
        port = sys.argv[1] if len(sys.argv) > 1 else "11497"
        cls.bag = os.path.join(cls.dir, "flight.bag")
        status = os.path.join(cls.dir, "status")
        roslaunch(port, ["experiment.launch", "name:=" + EXPERIMENT, "results_dir:=" + cls.dir, "status_file:=" + status,
                         "record:=true", "bag:=" + cls.bag], os.path.join(cls.dir, "record.log"))
        with open(status) as f:
            cls.status = f.read()
        cls.replays = []
        for rate in ("1", "5"):
            out = os.path.join(cls.dir, "replay_rate%s.bag" % rate)
            log = os.path.join(cls.dir, "replay_rate%s.log" % rate)
            roslaunch(port, ["replay.launch", "bag:=" + cls.bag, "out:=" + out, "rate:=" + rate], log)
            with open(log) as f:
                cls.replays.append((out, f.read()))

    @classmethod
    def tearDownClass(cls):
        remove_run_dir(cls.dir)

    def test_the_bag_holds_every_sample(self):
        self.assertTrue(self.status.startswith("ok "), self.status)
        self.assertTrue(os.path.isfile(self.bag), "no bag (a %s.active would mean it was cut short)" % self.bag)
        with rosbag.Bag(self.bag) as bag:
            topics = bag.get_type_and_topic_info().topics
            for topic in DOCUMENTED:
                self.assertIn(topic, topics, "not recorded: %s (recorded: %s)" % (topic, sorted(topics)))
            self.assertNotIn("/tof/points", topics)  # only with record_tof:=true
            self.assertEqual(topics["/command/actuators"].msg_type, "omav_inspection/Actuators")
            for topic in CHAIN:
                stamps = [m.header.stamp.to_nsec() for _, m, _ in bag.read_messages(topics=[topic])]
                gaps = [(a / 1e9, b / 1e9) for a, b in zip(stamps, stamps[1:]) if b - a != PERIOD_NS]
                self.assertEqual(gaps, [], "%s: stamps not every 4 ms (first gaps %s)" % (topic, gaps[:5]))
                self.assertGreaterEqual(len(stamps), 16.0 * 250, topic)  # the whole run
            estimates = {m.header.stamp.to_nsec(): m.wrench.force for _, m, _ in
                         bag.read_messages(topics=["/wrench_estimate"])}
        rows = 0
        with open(os.path.join(self.dir, EXPERIMENT + ".csv")) as f:
            for row in csv.DictReader(f):
                stamp = int(round(float(row["t"]) * 1e9))
                self.assertIn(stamp, estimates, "the recorder saw an estimate at t = %s s the bag lacks" % row["t"])
                f_bag = estimates[stamp]
                for value, key in zip((f_bag.x, f_bag.y, f_bag.z), ("est_fx", "est_fy", "est_fz")):
                    self.assertAlmostEqual(value, float(row[key]), delta=1e-6 * max(1.0, abs(value)), msg=key)
                rows += 1
        self.assertGreater(rows, 1000)

    def test_the_replay_reproduces_the_recorded_estimate(self):
        # Every recorded estimate whose odometry and wrench_applied are in the bag is replayed, equal. The recorder's
        # topics end within a few samples of each other (each has its own queue; a run ended with 2 estimates
        # beyond the last odometry), so the count is of those inside the inputs' window.
        window = replay_diff.input_window(self.bag, ["/odometry", "/wrench_applied", "/wrench_estimate"])
        with rosbag.Bag(self.bag) as bag:  # the recorded estimates whose inputs are in the bag
            recorded = sum(1 for _, m, _ in bag.read_messages(topics=["/wrench_estimate"])
                           if window[0] <= m.header.stamp.to_nsec() <= window[1])
        for out, log in self.replays:
            self.assertIn("replay matches the recording", log, log[-2000:])
            table = io.StringIO()
            ok = replay_diff.diff_bags(self.bag, out, [("/wrench_estimate", "/replay/wrench_estimate")], 1e-9, table,
                                       window)
            self.assertTrue(ok, table.getvalue())
            with rosbag.Bag(out) as bag:
                self.assertGreaterEqual(bag.get_message_count(topic_filters=["/replay/wrench_estimate"]), recorded)

    def test_two_replays_are_identical(self):
        (a, _), (b, _) = self.replays
        table = io.StringIO()
        ok = replay_diff.diff_bags(a, b, [("/replay/wrench_estimate", "/replay/wrench_estimate")], 0.0, table)
        self.assertTrue(ok, table.getvalue())

    def test_the_diff_fails_a_difference_and_refuses_bad_input(self):
        # the recording against itself shifted: every force off by 1 mN on one sample
        changed = os.path.join(self.dir, "changed.bag")
        with rosbag.Bag(self.replays[0][0]) as src, rosbag.Bag(changed, "w") as dst:
            for i, (topic, msg, t) in enumerate(src.read_messages()):
                if i == 100:
                    msg.wrench.torque.z += 1e-3
                dst.write(topic, msg, t)
        table = io.StringIO()
        self.assertFalse(replay_diff.diff_bags(self.bag, changed, [("/wrench_estimate", "/replay/wrench_estimate")],
                                               1e-9, table))
        self.assertIn("wrench.torque.z", table.getvalue())
        self.assertIn("MISMATCH", table.getvalue())
        script = os.path.join(SCRIPTS, "replay_diff.py")
        for args in ([self.bag, os.path.join(self.dir, "missing.bag")], [self.bag, changed, "no_equals_sign"],
                     [self.bag, changed, "--tolerance", "-1"]):
            result = subprocess.run(["/usr/bin/python3", script] + args, capture_output=True, text=True)
            self.assertEqual(result.returncode, 2, "%s: %s" % (args, result.stderr))
            self.assertIn("replay_diff:", result.stderr)
        result = subprocess.run(["/usr/bin/python3", script, self.bag, changed], capture_output=True, text=True)
        self.assertEqual(result.returncode, 1, result.stdout)


class RecordReplayTof(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="omav_test_record_replay_tof_")
        port = sys.argv[1] if len(sys.argv) > 1 else "11497"
        cls.bag = os.path.join(cls.dir, "tof.bag")
        env = dict(os.environ, ROS_MASTER_URI="http://localhost:%s" % port)
        with open(os.path.join(cls.dir, "record.log"), "w") as log:
            sim = subprocess.Popen(["roslaunch", "-p", port, "omav_inspection", "sim.launch", "scene:=whiteboard",
                                    "mode:=realtime", "record:=true", "record_tof:=true", "bag:=" + cls.bag],
                                   env=env, stdout=log, stderr=subprocess.STDOUT)
            time.sleep(8.0)
            sim.send_signal(signal.SIGINT)
            sim.wait(timeout=60)
        cls.out = os.path.join(cls.dir, "tof_replay.bag")
        log = os.path.join(cls.dir, "replay.log")
        roslaunch(port, ["replay.launch", "bag:=" + cls.bag, "out:=" + cls.out, "surface:=true"], log)
        with open(log) as f:
            cls.log = f.read()

    @classmethod
    def tearDownClass(cls):
        remove_run_dir(cls.dir)

    def test_the_surface_estimate_is_reproduced(self):
        self.assertTrue(os.path.isfile(self.bag), "no bag (a .active one would mean it was cut short)")
        with rosbag.Bag(self.bag) as bag:
            clouds = bag.get_message_count(topic_filters=["/tof/points"])
            valid = sum(m.valid for _, m, _ in bag.read_messages(topics=["/surface/estimate"]))
        self.assertGreater(clouds, 50)  # 45 Hz
        self.assertGreater(valid, 50)   # the board 0.45 m ahead of the tool: fitted
        self.assertIn("/surface/estimate", self.log)  # the table's row
        table = io.StringIO()
        ok = replay_diff.diff_bags(self.bag, self.out, [("/surface/estimate", "/replay/surface/estimate")], 1e-9,
                                   table, replay_diff.input_window(self.bag, ["/tof/points", "/surface/estimate"]))
        self.assertTrue(ok, table.getvalue())


class RecorderLaunchAndRefusals(unittest.TestCase):
    def test_vehicle_launch_records_the_onboard_set(self):
        result = subprocess.run(["roslaunch", "--dump-params", "omav_inspection", "vehicle.launch", "record:=true",
                                 "bag:=/tmp/flight.bag"], capture_output=True, text=True, timeout=60)
        self.assertEqual(result.returncode, 0, result.stderr)
        import yaml
        params = yaml.safe_load(result.stdout)
        topics = params["/flight_recorder/topics"]
        for topic in ["odometry", "wrench_applied", "command/actuators", "wrench_estimate", "surface/estimate",
                      "/tf", "/diagnostics_agg"]:
            self.assertIn(topic, topics)
        self.assertFalse([t for t in topics if "ground_truth" in t or t == "tof/points"], topics)  # no plant here
        self.assertEqual(params["/flight_recorder/bag"], "/tmp/flight.bag")

    def test_bad_parameters_are_refused_by_name(self):
        port = "11496"
        env = dict(os.environ, ROS_MASTER_URI="http://localhost:%s" % port)
        core = subprocess.Popen(["roscore", "-p", port], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        try:
            import rosgraph
            master = rosgraph.Master("/test_record_replay", master_uri=env["ROS_MASTER_URI"])
            deadline = time.time() + 60.0
            while not master.is_online():  # a loaded machine takes seconds to start a roscore
                self.assertLess(time.time(), deadline, "roscore on port %s did not come up" % port)
                time.sleep(0.2)
            # (parameters as YAML, what the refusal names); set with rosparam: `_name:=` on a C++ command line
            # gives strings only
            cases = [({"topics": []}, "~topics"),  # an empty list: refused (read as empty or of the wrong type)
                     ({"topics": ["odometry"], "bag": "/tmp/flight.txt"}, "~bag = '/tmp/flight.txt' does not end"),
                     ({"topics": ["odometry", "odometry"]}, "holds 'odometry' twice"),
                     ({"topics": ["odometry"], "queue_size": 0}, "~queue_size = 0 is not in"),
                     ({"topics": ["odometry"], "wait_for": ["tf"]}, "~wait_for holds 'tf'"),
                     ({"topics": "odometry"}, "~topics (the topics to record) has the wrong type"),
                     ({}, "~topics (the topics to record) is missing")]
            import roslib.packages
            import yaml
            # the nodelet executable as roslaunch finds it (make test-asan puts a wrapper first)
            nodelet = roslib.packages.find_node("nodelet", "nodelet")[0]
            for params, expected in cases:
                subprocess.call(["rosparam", "delete", "/flight_recorder"], env=env, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
                if params:
                    subprocess.check_call(["rosparam", "set", "/flight_recorder", yaml.safe_dump(params)], env=env)
                try:
                    out = subprocess.run([nodelet, "standalone", "omav_inspection/FlightRecorder",
                                          "__name:=flight_recorder"], env=env, stdout=subprocess.PIPE,
                                         stderr=subprocess.STDOUT, text=True, timeout=2.5).stdout
                except subprocess.TimeoutExpired as e:  # refused: inert, alive until stopped
                    out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
                self.assertIn("refusing to start", out, params)
                self.assertIn(expected.replace("~", "/flight_recorder/"), out, params)
        finally:
            core.send_signal(signal.SIGINT)
            core.wait(timeout=30)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1] + sys.argv[2:])  # <port> [TestClass ...]
