#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Recorded against replayed: one topic of one bag against one topic of another, message by message, paired by
header stamp (never by order: bag topics arrive on separate connections).

    replay_diff.py RECORDED.bag REPLAYED.bag [TOPIC_A=TOPIC_B ...]

Without pairs: every replay/<t> topic of REPLAYED.bag against <t> of RECORDED.bag (what replay.launch writes).
Per pair it prints the messages on either side, how many share a stamp, how many are on one side only, how many
lie outside the replay's inputs (--inputs: a recording ends within a sample, its last outputs may lack their
inputs), and the largest difference over every numeric field (the header aside; a text or flag that differs counts as a
mismatch). Exit status 0 when every pair matched: the same stamps on both sides and every difference within
--tolerance (absolute, default 1e-9; 0 asks for identical values), 1 otherwise, 2 for unusable input.

replay_compare.py (the node replay.launch starts) prints the same table at the end of a replay.
"""
import argparse
import math
import sys

import rosbag

REPLAY_PREFIX = "/replay"


def flatten(msg, prefix=""):
    """[(field, value)] of a message, nested fields dotted, lists indexed; the header skipped."""
    out = []
    for slot in getattr(msg, "__slots__", []):
        if slot == "header" and not prefix:
            continue
        value = getattr(msg, slot)
        name = prefix + slot
        if hasattr(value, "__slots__") and not hasattr(value, "to_sec"):
            out.extend(flatten(value, name + "."))
        elif hasattr(value, "to_sec"):
            out.append((name, value.to_sec()))
        elif isinstance(value, (list, tuple)):
            for i, v in enumerate(value):
                if hasattr(v, "__slots__"):
                    out.extend(flatten(v, "%s[%d]." % (name, i)))
                else:
                    out.append(("%s[%d]" % (name, i), v))
        elif isinstance(value, bytes):
            out.append((name, value))
        else:
            out.append((name, value))
    return out


def by_stamp(messages):
    """{stamp in ns: message}; messages without a header are not comparable (refused by the caller)."""
    out = {}
    for m in messages:
        out[m.header.stamp.to_nsec()] = m
    return out


def compare(recorded, replayed, window=None):
    """Differences of two {stamp: message} maps: a dict of counts, the largest difference and its field. With a
    window (first, last stamp in ns, inclusive) only the messages inside it count; the others are `outside`."""
    outside = 0
    if window is not None:
        inside = lambda m: {k: v for k, v in m.items() if window[0] <= k <= window[1]}  # noqa: E731
        outside = len(recorded) + len(replayed)
        recorded, replayed = inside(recorded), inside(replayed)
        outside -= len(recorded) + len(replayed)
    common = sorted(set(recorded) & set(replayed))
    worst, worst_field, mismatched = 0.0, "", 0
    for stamp in common:
        a, b = flatten(recorded[stamp]), flatten(replayed[stamp])
        if [n for n, _ in a] != [n for n, _ in b]:
            mismatched += 1
            worst, worst_field = math.inf, "(message layout)"
            continue
        for (name, x), (_, y) in zip(a, b):
            if isinstance(x, (int, float)) and not isinstance(x, bool) and isinstance(y, (int, float)):
                d = abs(float(x) - float(y))
                if math.isnan(x) and math.isnan(y):
                    d = 0.0
                elif math.isnan(d):
                    d = math.inf
            else:
                d = 0.0 if x == y else math.inf
            if d > worst:
                worst, worst_field = d, name
    return {"recorded": len(recorded), "replayed": len(replayed), "matched": len(common),
            "recorded_only": len(set(recorded) - set(replayed)), "replayed_only": len(set(replayed) - set(recorded)),
            "outside": outside, "max_abs_diff": worst, "field": worst_field}


def read_topics(path, topics):
    """{topic: [message]} of `topics` in the bag at `path`."""
    out = {t: [] for t in topics}
    with rosbag.Bag(path) as bag:
        for topic, msg, _ in bag.read_messages(topics=list(topics)):
            out[topic].append(msg)
    return out


def default_pairs(replayed_path):
    with rosbag.Bag(replayed_path) as bag:
        topics = bag.get_type_and_topic_info().topics
    return [(t[len(REPLAY_PREFIX):], t) for t in sorted(topics) if t.startswith(REPLAY_PREFIX + "/")]


def report(rows, tolerance, out=sys.stdout):
    """Prints the table; True if every pair matched within `tolerance`."""
    ok = True
    out.write("%-26s %9s %9s %9s %9s %9s %8s %11s  %s\n" % ("recorded topic", "recorded", "replayed", "matched",
                                                              "rec only", "rep only", "outside", "max |diff|",
                                                              "field"))
    for topic, r in rows:
        good = r["recorded_only"] == 0 and r["replayed_only"] == 0 and r["matched"] > 0 and \
            r["max_abs_diff"] <= tolerance
        ok = ok and good
        out.write("%-26s %9d %9d %9d %9d %9d %8d %11.3g  %s%s\n" % (
            topic, r["recorded"], r["replayed"], r["matched"], r["recorded_only"], r["replayed_only"], r["outside"],
            r["max_abs_diff"], r["field"] or "-", "" if good else "   MISMATCH"))
    out.write("replay %s (tolerance %g)\n" % ("matches the recording" if ok else "DIFFERS from the recording",
                                             tolerance))
    return ok


def input_window(path, topics):
    """(first, last) stamp in ns that every one of `topics` in the bag covers: outputs stamped inside it have
    their inputs in the bag (a recording starts and ends within a sample of the chain, not on a sample)."""
    firsts, lasts = [], []
    with rosbag.Bag(path) as bag:
        for topic in topics:
            stamps = [m.header.stamp.to_nsec() for _, m, _ in bag.read_messages(topics=[topic])]
            if not stamps:
                raise ValueError("%s holds no %s" % (path, topic))
            firsts.append(min(stamps))
            lasts.append(max(stamps))
    return max(firsts), min(lasts)


def diff_bags(recorded_path, replayed_path, pairs, tolerance, out=sys.stdout, window=None):
    """Prints the table of `pairs` [(recorded topic, replayed topic)]; True if all matched. `window`: None, one
    (first, last) for every pair, or {recorded topic: (first, last)}."""
    if not pairs:
        pairs = default_pairs(replayed_path)
    if not pairs:
        raise ValueError("%s holds no %s/ topic to compare" % (replayed_path, REPLAY_PREFIX))
    recorded = read_topics(recorded_path, [a for a, _ in pairs])
    replayed = read_topics(replayed_path, [b for _, b in pairs])
    rows = []
    for a, b in pairs:
        for path, topic, msgs in ((recorded_path, a, recorded[a]), (replayed_path, b, replayed[b])):
            if msgs and not hasattr(msgs[0], "header"):
                raise ValueError("%s in %s has no header: nothing to pair by" % (topic, path))
        w = window.get(a) if isinstance(window, dict) else window
        rows.append((a, compare(by_stamp(recorded[a]), by_stamp(replayed[b]), w)))
    return report(rows, tolerance, out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("recorded")
    parser.add_argument("replayed")
    parser.add_argument("pairs", nargs="*", help="TOPIC_A=TOPIC_B (default: every /replay/<t> against <t>)")
    parser.add_argument("--tolerance", type=float, default=1e-9, help="largest absolute difference accepted")
    parser.add_argument("--inputs", nargs="+", default=[], metavar="TOPIC",
                        help="compare only stamps that these topics of RECORDED.bag and the recorded topic all cover "
                             "(the replay's inputs, e.g. /odometry /wrench_applied)")
    args = parser.parse_args()
    try:
        pairs = []
        for p in args.pairs:
            if p.count("=") != 1:
                raise ValueError("a pair is TOPIC_A=TOPIC_B, not '%s'" % p)
            pairs.append(tuple(p.split("=")))
        if not (args.tolerance >= 0):
            raise ValueError("--tolerance %g is not >= 0" % args.tolerance)
        window = None
        if args.inputs:
            if not pairs:
                pairs = default_pairs(args.replayed)
            window = {a: input_window(args.recorded, args.inputs + [a]) for a, _ in pairs}
        return 0 if diff_bags(args.recorded, args.replayed, pairs, args.tolerance, window=window) else 1
    except (ValueError, OSError, rosbag.ROSBagException) as e:
        sys.stderr.write("replay_diff: %s\n" % e)
        return 2


if __name__ == "__main__":
    sys.exit(main())
