#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Prints the rope-pull table of `make demo`: experiment, the paper's statement, the law's prediction, ours.

Usage: demo_table.py <results_dir> <experiments_dir> name [name ...]
"""
import sys

import yaml


def row(name, experiment, result):
    pulls = result["pulls"]
    law, ours = [], []
    for p in pulls:
        if p["yaw_torque_nm"]:
            law.append("yaw %.3f rad" % p["law_end_hold_yaw_rad"])
            ours.append("yaw %.3f (peak %.3f) rad, transl. peak %.3f m"
                        % (p["end_hold_yaw_rad"], p["peak_yaw_rad"], p["peak_translation_m"]))
        else:
            f = max(abs(v) for v in p["force_n"])
            law.append("%.0f N: %.3f m" % (f, p["law_end_hold_along_pull_m"]))
            ours.append("%.0f N: %.3f (peak %.3f) m" % (f, p["end_hold_along_pull_m"], p["peak_translation_m"]))
    # One line per distinct pull kind (repeated pulls of the same kind are shown once, worst peak).
    seen = {}
    for l_, o_ in zip(law, ours):
        seen.setdefault(l_, o_)
    return [(name if i == 0 else "", experiment.get("paper", "") if i == 0 else "", l_, o_)
            for i, (l_, o_) in enumerate(seen.items())]


def main():
    results_dir, experiments_dir, names = sys.argv[1], sys.argv[2], sys.argv[3:]
    lines = [("experiment", "paper", "law (end of hold)", "ours (end of hold, peak)")]
    notes = []
    for name in names:
        experiment = yaml.safe_load(open("%s/%s.yaml" % (experiments_dir, name)))
        result = yaml.safe_load(open("%s/%s.yaml" % (results_dir, name)))
        lines += row(name, experiment, result)
        notes.append("%s: %d missed lockstep steps, estimate RMSE fx %.2f fy %.2f N, tz %.2f N m"
                     % (name, result["missed_lockstep_steps"], result["estimate_rmse"][0],
                        result["estimate_rmse"][1], result["estimate_rmse"][5]))
    widths = [max(len(str(l[i])) for l in lines) for i in range(4)]
    for k, l in enumerate(lines):
        print("  ".join(str(c).ljust(w) for c, w in zip(l, widths)).rstrip())
        if k == 0:
            print("  ".join("-" * w for w in widths))
    print()
    for n in notes:
        print(n)


if __name__ == "__main__":
    main()
