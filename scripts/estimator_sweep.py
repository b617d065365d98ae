#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The K_I sweep of issue 13: how fast may the momentum observer be under onboard estimation?

    estimator_sweep.py sweep  [--gains 1 2 3 ...] [--experiment force_eval_1] [--out DIR]
    estimator_sweep.py verify [--configuration fast | --gains 6 6 6 1 1 1] [--tests rope_pull_3 ...]
                              [--build build] [--out DIR]

sweep: for each K, the experiment (a force evaluation: 10 s of hover before its approach) runs with
K_I = [K, K, K, 1, 1, 1] (a copy of config/controller.yaml whose paper gains are replaced), then
scripts/force_eval.py. Prints, per K, the hover estimate's standard deviation per force axis and the RMSE
against the wall's sensor, and, per force axis, the highest K whose hover std stays <= 0.3 N (MAX_HOVER_STD_N).
The torque gains stay at the paper's 1: there is no torque sensor to judge them (the paper: "torque error was not
evaluated"). Results in DIR/sweep.json.

verify: runs the closed-loop rostests (build/closed_loop_<name>.test) with the named configuration's K_I in place
of the paper's, into DIR (not the build's results), and prints which pass: the second half of the criterion,
"every rope-pull and contact test still passes". Tests that compare with another experiment run after it (the
order given; the default order has rope_pull_3 before 1 and 2, rope_pull_5 before 4).

Run from the repository root with build/devel/setup.bash sourced. Exits 1 if a run fails to run.
"""
import argparse
import json
import os
import re
import subprocess
import sys

import yaml

MAX_HOVER_STD_N = 0.3
CONTROLLER = "config/controller.yaml"
DEFAULT_TESTS = ["rope_pull_3", "rope_pull_1", "rope_pull_2", "rope_pull_5", "rope_pull_4", "law_body_translation",
                 "law_body_rotation", "law_tool_frame", "push_and_slide", "tof_servoing", "contact_ndt",
                 "contact_ndt_force"]  # the force evaluations have their own _fast files


def controller_with_gains(gains, path):
    """A copy of controller.yaml with wrench_estimator.gain_per_s replaced (the line, comments kept)."""
    with open(CONTROLLER) as f:
        text = f.read()
    line = re.compile(r"^(  gain_per_s: )\[[^\]]*\]", re.M)
    if len(line.findall(text)) < 1:
        sys.exit("estimator_sweep: no '  gain_per_s: [...]' line in %s" % CONTROLLER)
    text = line.sub(lambda m: m.group(1) + "[" + ", ".join("%g" % g for g in gains) + "]", text, count=1)
    with open(path, "w") as f:
        f.write(text)
    return path


def run_experiment(name, results_dir, controller):
    os.makedirs(results_dir, exist_ok=True)
    status = os.path.join(results_dir, name + ".status")
    log = os.path.join(results_dir, name + ".log")
    with open(log, "w") as out:
        subprocess.call(["roslaunch", "omav_inspection", "experiment.launch", "name:=" + name,
                         "results_dir:=" + results_dir, "status_file:=" + status, "controller_config:=" + controller],
                        stdout=out, stderr=subprocess.STDOUT)
    with open(status) as f:
        if not f.read().startswith("ok "):
            sys.exit("estimator_sweep: %s did not finish, see %s" % (name, log))
    analysis = subprocess.run([sys.executable, "scripts/force_eval.py", results_dir, name], capture_output=True,
                              text=True)
    if analysis.returncode != 0:
        sys.exit("estimator_sweep: force_eval.py failed on %s: %s" % (name, analysis.stdout + analysis.stderr))
    with open(os.path.join(results_dir, name + ".yaml")) as f:
        return yaml.safe_load(f)


def sweep(args):
    rows = []
    for k in args.gains:
        gains = [k, k, k, 1.0, 1.0, 1.0]
        directory = os.path.join(args.out, "k_%g" % k)
        os.makedirs(directory, exist_ok=True)
        controller = controller_with_gains(gains, os.path.join(directory, "controller.yaml"))
        results = run_experiment(args.experiment, directory, controller)
        e = results["force_eval"]
        rows.append({"k_i": k, "hover_std_n": e["hover_std_n"], "rmse_n": e["rmse_n"],
                     "untared_rmse_n": e["untared_rmse_n"], "mission_done": results["mission"]["done"]})
        print("K_I %5.2f: hover std %.3f %.3f %.3f N, RMSE %.2f %.2f %.2f N, mission done %d" % (
            k, *e["hover_std_n"], *e["rmse_n"], results["mission"]["done"]), flush=True)
    best = []
    for axis in range(3):
        ok = [r["k_i"] for r in rows if r["hover_std_n"][axis] <= MAX_HOVER_STD_N and r["mission_done"] == 1]
        best.append(max(ok) if ok else None)
    print("\n%s with K_I = [K, K, K, 1, 1, 1], onboard estimation" % args.experiment)
    print("%8s | %-23s | %-23s | %s" % ("K_I", "hover std fx fy fz [N]", "RMSE fx fy fz [N]", "done"))
    for r in rows:
        print("%8.2f | %6.3f  %6.3f  %6.3f   | %6.2f  %6.2f  %6.2f   | %d" % (
            r["k_i"], *r["hover_std_n"], *r["rmse_n"], r["mission_done"]))
    print("highest K_I with hover std <= %.1f N: fx %s, fy %s, fz %s" % (MAX_HOVER_STD_N, *best))
    with open(os.path.join(args.out, "sweep.json"), "w") as f:
        json.dump({"experiment": args.experiment, "max_hover_std_n": MAX_HOVER_STD_N, "rows": rows,
                   "highest_k_i": best}, f, indent=2)


def verify(args):
    with open(CONTROLLER) as f:
        config = yaml.safe_load(f)
    try:
        gains = args.gains or config["wrench_estimator"]["configurations"][args.configuration]["gain_per_s"]
    except (KeyError, TypeError):
        sys.exit("estimator_sweep: %s has no wrench_estimator.configurations.%s" % (CONTROLLER, args.configuration))
    if len(gains) != 6:
        sys.exit("estimator_sweep: K_I needs 6 values, not %s" % gains)
    os.makedirs(args.out, exist_ok=True)
    controller = controller_with_gains(gains, os.path.join(args.out, "controller.yaml"))
    results_dir = os.path.join(os.path.abspath(args.out), "results")
    failed = []
    for name in args.tests:
        launch = os.path.join(args.build, "closed_loop_%s.test" % name)
        log = os.path.join(args.out, name + ".log")
        with open(log, "w") as out:
            rc = subprocess.call(["rostest", launch, "controller_config:=" + controller, "results_dir:=" + results_dir],
                                 stdout=out, stderr=subprocess.STDOUT)
        print("%-22s %s (K_I %s)" % (name, "passed" if rc == 0 else "FAILED, see " + log, gains), flush=True)
        if rc != 0:
            failed.append(name)
    print("%d of %d closed-loop tests pass with K_I %s" % (len(args.tests) - len(failed), len(args.tests), gains))
    return 1 if failed else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="mode", required=True)
    s = sub.add_parser("sweep")
    s.add_argument("--gains", type=float, nargs="+", default=[1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 6.0])
    s.add_argument("--experiment", default="force_eval_1")
    s.add_argument("--out", default="/tmp/estimator_sweep")
    v = sub.add_parser("verify")
    v.add_argument("--configuration", default="fast")
    v.add_argument("--gains", type=float, nargs="+", help="K_I [fx fy fz tx ty tz] instead of a configuration's")
    v.add_argument("--tests", nargs="+", default=DEFAULT_TESTS)
    v.add_argument("--build", default="build")
    v.add_argument("--out", default="/tmp/estimator_verify")
    args = parser.parse_args()
    if args.mode == "sweep":
        sweep(args)
        return 0
    return verify(args)


if __name__ == "__main__":
    sys.exit(main())
