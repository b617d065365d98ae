#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The replay node of launch/replay.launch: plays a recorded bag into the replayed nodelets, records what they
publish under /replay/, and prints the recorded-against-replayed table (replay_diff.py) when the bag is done.

It starts `rosbag play` itself, once each of its /replay/<t> subscriptions is connected, so the first replayed
message cannot be missed; the player waits for the nodelets' subscriptions in turn (--wait-for-subscribers) and
makes the clock from the bag (--clock) and stays up after the bag (--keep-alive). Done when the clock has passed the
bag's last input and every compared topic has as many replayed messages as recorded ones (or none came for ~idle_s
of wall time); then it stops the player.

Private parameters:
  ~bag        the recorded bag
  ~out        the bag the replayed messages are written to (/replay/<t>, stamped with the ROS time of arrival)
  ~compared   [[output, input, ...], ...]: recorded topics whose /replay/<output> twin is recorded and compared,
              each with the topics it is made from; those are played from the bag
  ~rate       playback rate [-], ~tolerance [abs] of the table, ~idle_s [s wall], ~max_wall_s [s wall]
The exit status is 0 if the replay matched the recording within ~tolerance, 1 otherwise (roslaunch reports it).
"""
import os
import signal
import subprocess
import sys
import threading
import time

import genpy
import rosbag
import roslib.message
import rospy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import replay_diff  # noqa: E402


def main():
    rospy.init_node("replay")
    bag_path = rospy.get_param("~bag")
    out_path = rospy.get_param("~out")
    chains = rospy.get_param("~compared")
    rate = float(rospy.get_param("~rate", 1.0))
    tolerance = float(rospy.get_param("~tolerance", 1e-9))
    idle_s = float(rospy.get_param("~idle_s", 3.0))
    max_wall_s = float(rospy.get_param("~max_wall_s", 600.0))
    problems = []
    if not os.path.isfile(bag_path):
        problems.append("~bag = '%s' is not a file" % bag_path)
    if not out_path.endswith(".bag") or os.path.abspath(out_path) == os.path.abspath(bag_path):
        problems.append("~out = '%s' must be a .bag other than ~bag" % out_path)
    if not (rate > 0.0 and rate <= 100.0):
        problems.append("~rate = %g is not in (0, 100]" % rate)
    if not (tolerance >= 0.0):
        problems.append("~tolerance = %g is not >= 0" % tolerance)
    if not isinstance(chains, list) or not chains or \
            not all(isinstance(c, list) and len(c) >= 2 and all(isinstance(t, str) for t in c) for c in chains):
        problems.append("~compared = %s is not a list of [output, input, ...] topic lists" % (chains,))
        chains = []
    compared = [c[0] for c in chains]
    inputs = {c[0]: c[1:] for c in chains}
    played = sorted(set(t for c in chains for t in c[1:]))
    if problems:
        rospy.logfatal("replay: refusing to start: %s", "; ".join(problems))
        return 2
    with rosbag.Bag(bag_path) as bag:
        info = bag.get_type_and_topic_info().topics
    resolved = {t: rospy.resolve_name(t) for t in played + compared}
    missing = [t for t in played + compared if resolved[t] not in info]
    if missing:
        rospy.logfatal("replay: %s holds no %s (it has %s)", bag_path, ", ".join(missing), ", ".join(sorted(info)))
        return 2

    lock = threading.Lock()
    received = {t: [] for t in compared}
    last_arrival = [time.time()]

    def on_message(msg, topic):
        stamp = rospy.get_rostime()
        with lock:
            received[topic].append((max(stamp, genpy.Time(0, 1)), msg))
            last_arrival[0] = time.time()

    subscribers = []
    for t in compared:
        cls = roslib.message.get_message_class(info[resolved[t]].msg_type)
        subscribers.append(rospy.Subscriber(replay_diff.REPLAY_PREFIX + resolved[t], cls, on_message, callback_args=t,
                                            queue_size=None, tcp_nodelay=True))
    start = time.time()
    while not rospy.is_shutdown() and any(s.get_num_connections() == 0 for s in subscribers):
        if time.time() - start > 60.0:
            rospy.logfatal("replay: no replayed nodelet publishes %s after 60 s",
                           ", ".join(s.name for s in subscribers if s.get_num_connections() == 0))
            return 2
        time.sleep(0.05)

    # --queue: the player's outgoing queue per topic; its default 100 dropped the first 53 samples of a rate-5 replay
    # on a loaded machine, before the connection drained
    # --keep-alive: the player stays up after its last message, so what its outgoing queues still hold reaches the
    # nodelets (a player that exits drops it: the last 19 samples of a rate-5 replay on a loaded machine); this
    # node stops it once the clock has passed the bag's end and the outputs are complete (or idle).
    command = ["rosbag", "play", bag_path, "--quiet", "--clock", "--hz=1000", "--queue=100000", "--keep-alive",
               "--rate=%g" % rate, "--wait-for-subscribers", "--topics"] + [resolved[t] for t in played]
    with rosbag.Bag(bag_path) as bag:
        end = max(t.to_sec() for _, _, t in bag.read_messages(topics=[resolved[p] for p in played], raw=True))
    rospy.loginfo("replay: %s (the bag's inputs end at %.3f s)", " ".join(command), end)
    player = subprocess.Popen(command)
    expected = {t: info[resolved[t]].message_count for t in compared}
    while not rospy.is_shutdown():
        time.sleep(0.05)
        with lock:
            complete = all(len(received[t]) >= expected[t] for t in compared)
            idle = time.time() - last_arrival[0]
        if player.poll() is not None:
            rospy.logerr("replay: rosbag play exited with %d", player.returncode)
            break
        if rospy.get_rostime().to_sec() >= end and (complete or idle > idle_s):
            break
        if time.time() - start > max_wall_s:
            rospy.logerr("replay: stopped after ~max_wall_s = %g s", max_wall_s)
            break
    if player.poll() is None:
        player.send_signal(signal.SIGINT)
        try:
            player.wait(timeout=10)
        except subprocess.TimeoutExpired:
            player.kill()
            player.wait()
    for s in subscribers:
        s.unregister()
    with lock, rosbag.Bag(out_path, "w") as out:
        for t in compared:
            for stamp, msg in received[t]:
                out.write(replay_diff.REPLAY_PREFIX + resolved[t], msg, stamp)
    rospy.loginfo("replay: %s written (%s)", out_path,
                  ", ".join("%s %d" % (t, len(received[t])) for t in compared))
    sys.stdout.write("replay of %s at rate %g, %s against the recording:\n" % (bag_path, rate, out_path))
    # Compared where the recording holds the output and all the inputs it is made from (it starts and ends
    # within a sample of the chain): for each compared topic, the stamps every played topic and it cover.
    window = {resolved[t]: replay_diff.input_window(bag_path, [resolved[i] for i in inputs[t]] + [resolved[t]])
              for t in compared}
    ok = replay_diff.diff_bags(bag_path, out_path, [(resolved[t], replay_diff.REPLAY_PREFIX + resolved[t])
                                                    for t in compared], tolerance, window=window)
    sys.stdout.flush()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
