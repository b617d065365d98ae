#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The chain at the speed of its parts (make bench): one run, one table, one JSON.

1. The ROS-free baseline (Google Benchmark binaries of this build): the lockstep chain without ROS
   (bench_plant_lockstep BM_LockstepSample: plant, allocator, predictor, a PID), one ToF cast by one thread and by
   two (bench_plant BM_TofCast, wall time per frame) and one surface estimate (bench_surface BM_SurfaceEstimate, 30 cm ahead, no outliers, a fresh
   cloud) per frame.
2. The chain's latency through the real nodelets, odometry -> WrenchEstimator -> ImpedanceController ->
   Allocator -> command/actuators (bench/chain_latency.launch, the ChainProbe nodelet), in realtime: in one
   manager at 250 Hz and 1 kHz, the same nodelets as separate processes (nodelet standalone) at both rates,
   and the manager under a 5 kHz odometry flood.
3. The lockstep real-time factor of the whole simulated stack (launch/sim.launch, the whiteboard scene, the
   vehicle hovering 0.9 m from the board) without and with the ToF camera: sim time over wall time between the
   plant's diagnostics (stamped in sim time, received in wall time), after a warm-up.

Nothing here asserts: the targets of issue 18 are printed beside the numbers. A scenario that produced no
number fails the run (exit 1). Each ROS launch gets its own master port, so a running ctest is not disturbed
(but it does share the CPU: the machine's load average is in the JSON).
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(HERE)
SAMPLE_S = 0.004  # [s] the 250 Hz control sample


def run_benchmark(binary, name_filter):
    """Runs one Google Benchmark binary on a filter; returns its benchmarks (name -> JSON object)."""
    run = subprocess.run([binary, "--benchmark_filter=" + name_filter, "--benchmark_format=json"],
                         check=True, capture_output=True, text=True)
    if not run.stdout.strip():
        raise RuntimeError("%s --benchmark_filter=%s gave nothing: %s" % (binary, name_filter, run.stderr.strip()))
    return {b["name"]: b for b in json.loads(run.stdout)["benchmarks"]}


def to_us(b):
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b["time_unit"]]
    return b["real_time"] * scale


def ros_free(build):
    lib = os.path.join(build, "devel", "lib", "omav_inspection")
    exe = lambda n: os.path.join(lib, n) if os.path.exists(os.path.join(lib, n)) else os.path.join(build, n)
    chains = run_benchmark(exe("bench_plant_lockstep"), "BM_LockstepSample/")
    chain, free = chains["BM_LockstepSample/whiteboard"], chains["BM_LockstepSample/free_flight"]
    casts = run_benchmark(exe("bench_plant"), "BM_TofCast/")
    cast, cast_2 = casts["BM_TofCast/threads:1/real_time"], casts["BM_TofCast/threads:2/real_time"]
    name = "BM_SurfaceEstimate/outliers_pct:0/distance_cm:30/fresh:1"
    surface = run_benchmark(exe("bench_surface"), name + "$")[name]
    return {
        # in the lockstep runs' scene (whiteboard), and in free flight
        "ros_free_chain": {"us_per_sample": to_us(chain), "real_time_factor": chain["real_time_factor"]},
        "ros_free_chain_free_flight": {"us_per_sample": to_us(free), "real_time_factor": free["real_time_factor"]},
        "tof_cast": {"us_per_frame": to_us(cast)},
        "tof_cast_2_threads": {"us_per_frame": to_us(cast_2)},  # tof.cast_threads 2, as config/plant.yaml
        "surface_estimate": {"us_per_frame": to_us(surface), "points": surface.get("points")},
    }


class Launch:
    """roslaunch on its own master port; stopped with SIGINT (then SIGKILL) on exit."""
    port = 11490

    def __init__(self, args, log_path):
        Launch.port += 1
        self.env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % Launch.port)
        self.log = open(log_path, "w")
        self.proc = subprocess.Popen(["roslaunch", "-p", str(Launch.port)] + args, env=self.env,
                                     stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)

    def alive(self):
        return self.proc.poll() is None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.alive():
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        self.log.close()


def latency(standalone, rate_hz, samples, work, serve_chain=True):
    label = "%s_%d_hz%s" % ("standalone" if standalone else "manager", round(rate_hz),
                            "" if serve_chain else "_chain_thread")
    result = os.path.join(work, label + ".json")
    log = os.path.join(work, label + ".log")
    args = [os.path.join(HERE, "chain_latency.launch"), "standalone:=%s" % str(standalone).lower(),
            "rate_hz:=%g" % rate_hz, "samples:=%d" % samples, "result_path:=" + result, "label:=" + label,
            "serve_chain:=%s" % str(serve_chain).lower()]
    limit_s = 60.0 + 1.2 * samples / rate_hz
    start = time.monotonic()
    with Launch(args, log) as launch:
        while not os.path.exists(result) and launch.alive() and time.monotonic() - start < limit_s:
            time.sleep(0.2)
    if not os.path.exists(result):
        raise RuntimeError("%s produced no result within %.0f s (see %s)" % (label, limit_s, log))
    with open(result) as f:
        return json.load(f)


def listen(warmup_s, measure_s):
    """--listen (a child process: rospy initialises once per process): the plant's diagnostics as JSON lines."""
    import rospy
    from diagnostic_msgs.msg import DiagnosticArray
    seen = []  # (wall s, sim s, samples, missed steps, ToF frames, ToF frames the plant waited for)

    def on_diagnostics(msg):
        for s in msg.status:
            if s.hardware_id == "plant_sim":
                v = {kv.key: kv.value for kv in s.values}
                if "samples" in v:
                    seen.append((time.monotonic(), msg.header.stamp.to_sec(), int(v["samples"]),
                                 int(v.get("missed_steps", "0")), int(v.get("tof_frames", "0")),
                                 int(v.get("tof_waits", "0"))))

    rospy.init_node("chain_bench", anonymous=True, disable_signals=True)
    rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics, queue_size=100)
    deadline = time.monotonic() + 90.0
    while time.monotonic() < deadline and not (seen and seen[-1][1] > 0.0):
        time.sleep(0.1)
    if not seen:
        print(json.dumps({"error": "no plant diagnostics within 90 s"}))
        return 1
    t_start = time.monotonic() + warmup_s
    while time.monotonic() < t_start + measure_s:
        time.sleep(0.1)
    print(json.dumps([s for s in seen if s[0] >= t_start]))
    return 0


def lockstep_rtf(publish_tof, warmup_s, measure_s, work):
    """Sim time over wall time of sim.launch in lockstep, from the plant's diagnostics."""
    label = "lockstep_%s" % ("tof" if publish_tof else "no_tof")
    log = os.path.join(work, label + ".log")
    args = ["omav_inspection", "sim.launch", "scene:=whiteboard", "rviz:=false", "mode:=lockstep",
            "publish_tof:=%s" % str(publish_tof).lower()]
    with Launch(args, log) as launch:
        time.sleep(1.0)  # the master
        out = subprocess.run([sys.executable, os.path.abspath(__file__), "--listen", str(warmup_s), str(measure_s)],
                             env=launch.env, capture_output=True, text=True, timeout=120.0 + warmup_s + measure_s)
    try:
        window = json.loads(out.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        raise RuntimeError("%s: the listener said %r %r (see %s)" % (label, out.stdout, out.stderr[-500:], log))
    if isinstance(window, dict) or len(window) < 2:
        raise RuntimeError("%s: the plant reported too little after the warm-up: %s (see %s)" % (label, window, log))
    (w0, t0, n0, m0, f0, c0), (w1, t1, n1, m1, f1, c1) = window[0], window[-1]
    # tof_waits: frames whose cast was not done when they were due, i.e. the plant waited for the camera's thread
    return {"real_time_factor": (t1 - t0) / (w1 - w0), "sim_s": t1 - t0, "wall_s": w1 - w0,
            "us_per_sample": 1e6 * (w1 - w0) / max(1, n1 - n0), "missed_steps": m1 - m0, "tof_frames": f1 - f0,
            "tof_waits": c1 - c0}


def lockstep_rtf_median(publish_tof, warmup_s, measure_s, work, repeats):
    """The median of `repeats` runs (they spread: 21x to 34x without ToF on the 2-core VM), with each run's."""
    runs = [lockstep_rtf(publish_tof, warmup_s, measure_s, work) for _ in range(repeats)]
    runs.sort(key=lambda r: r["real_time_factor"])
    median = dict(runs[len(runs) // 2])
    median["runs_real_time_factor"] = [r["real_time_factor"] for r in runs]
    median["missed_steps"] = sum(r["missed_steps"] for r in runs)
    median["tof_waits_of_frames"] = [sum(r["tof_waits"] for r in runs), sum(r["tof_frames"] for r in runs)]
    return median


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(SOURCE, "build"))
    ap.add_argument("--out", default=None, help="JSON path (default <build>/bench/chain.json)")
    ap.add_argument("--samples", type=int, default=10000, help="measured latency samples per scenario")
    ap.add_argument("--rtf-warmup-s", type=float, default=5.0)
    ap.add_argument("--rtf-measure-s", type=float, default=20.0)
    ap.add_argument("--rtf-repeats", type=int, default=3, help="lockstep runs per case (the median is reported)")
    ap.add_argument("--only", choices=["ros_free", "latency", "lockstep"], action="append")
    ap.add_argument("--listen", nargs=2, type=float, metavar=("WARMUP_S", "MEASURE_S"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.listen:
        return listen(*a.listen)
    out = a.out or os.path.join(a.build, "bench", "chain.json")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    work = tempfile.mkdtemp(prefix="chain_bench_")
    parts = a.only or ["ros_free", "latency", "lockstep"]
    r = {"load_average_start": os.getloadavg(), "cpus": os.cpu_count(), "logs": work}
    failures = []

    def attempt(key, fn, *args):
        print("chain_bench: %s ..." % key, flush=True)
        try:
            r[key] = fn(*args)
        except (RuntimeError, subprocess.CalledProcessError, KeyError, ValueError) as e:
            failures.append("%s: %s" % (key, e))
            print("chain_bench: %s FAILED: %s" % (key, e), file=sys.stderr, flush=True)

    if "ros_free" in parts:
        attempt("ros_free", ros_free, a.build)
    if "latency" in parts:
        for standalone, rate in [(False, 250.0), (False, 1000.0), (True, 250.0), (True, 1000.0)]:
            attempt("latency_%s_%d_hz" % ("standalone" if standalone else "manager", rate), latency, standalone,
                    rate, a.samples, work)
        for rate in (250.0, 1000.0):
            attempt("latency_manager_%d_hz_chain_thread" % rate, latency, False, rate, a.samples, work, False)
        # The flood on the chain's own thread: what a source that does not serve the chain sees, queues dropping.
        attempt("latency_manager_flood_5000_hz", latency, False, 5000.0, a.samples, work, False)
    if "lockstep" in parts:
        for tof in (False, True):
            attempt("lockstep_%s" % ("tof" if tof else "no_tof"), lockstep_rtf_median, tof, a.rtf_warmup_s,
                    a.rtf_measure_s, work, a.rtf_repeats)
    r["load_average_end"] = os.getloadavg()
    r["failures"] = failures
    with open(out, "w") as f:
        json.dump(r, f, indent=2)

    print("\n%-44s %12s %12s %12s   %s" % ("the chain (issue 18)", "p50 / value", "p99", "max", "target"))
    for key, target in [("latency_manager_250_hz", "p99 <= 200 us"), ("latency_manager_1000_hz", ""),
                        ("latency_manager_250_hz_chain_thread", "one wake-up"),
                        ("latency_manager_1000_hz_chain_thread", "one wake-up"),
                        ("latency_standalone_250_hz", "reference"), ("latency_standalone_1000_hz", "reference"),
                        ("latency_manager_flood_5000_hz", "p99 <= 2000 us, drops counted")]:
        if key in r:
            x = r[key]
            extra = " (%d of %d dropped)" % (x["dropped"], x["samples"]) if x["dropped"] else ""
            print("%-44s %9.1f us %9.1f us %9.1f us   %s%s" % (key, x["p50_us"], x["p99_us"], x["max_us"], target,
                                                               extra))
    if "ros_free" in r:
        x = r["ros_free"]
        for key, what in (("ros_free_chain", "whiteboard"), ("ros_free_chain_free_flight", "free flight")):
            print("%-44s %9.1f x  %9.1f us %12s   %s" % (key + " real_time_factor, us/sample",
                                                         x[key]["real_time_factor"], x[key]["us_per_sample"], "",
                                                         "the ceiling, " + what))
        print("%-44s %9.1f us %12s %12s" % ("tof_cast per frame, 1 thread", x["tof_cast"]["us_per_frame"], "", ""))
        print("%-44s %9.1f us %12s %12s" % ("tof_cast per frame, 2 threads", x["tof_cast_2_threads"]["us_per_frame"],
                                            "", ""))
        print("%-44s %9.1f us %12s %12s" % ("surface_estimate per frame", x["surface_estimate"]["us_per_frame"], "",
                                            ""))
    for key, target in [("lockstep_no_tof", ">= 30x"), ("lockstep_tof", ">= 10x")]:
        if key in r:
            x = r[key]
            print("%-44s %9.1f x  %9.1f us %12s   %s (median of %s x)%s" % (
                key + " real_time_factor, us/sample", x["real_time_factor"], x["us_per_sample"], "", target,
                " ".join("%.1f" % v for v in x["runs_real_time_factor"]),
                " (%d missed steps)" % x["missed_steps"] if x["missed_steps"] else ""))
            if x["tof_waits_of_frames"][1]:
                print("%-44s %9d of %d frames" % ("  the plant waited for the ToF cast", *x["tof_waits_of_frames"]))
    print("load average %.2f at the start, %.2f at the end, %d CPUs; JSON %s, logs %s" %
          (r["load_average_start"][0], r["load_average_end"][0], r["cpus"], out, work))
    if failures:
        print("chain_bench: %d scenario(s) produced no number:\n  %s" % (len(failures), "\n  ".join(failures)),
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
