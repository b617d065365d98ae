#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""The force evaluation of Section VI-F (issue 13), offline, on one run's recorded results:

    force_eval.py <results_dir> <name>

Reads <name>.yaml (the mission's steps, the planner's tares), <name>.csv (the wrench estimate in base_link, the
ground-truth pose), <name>_force_sensor.csv (the wall's sensor, world axes, the force the tool applies to the wall)
and <name>_onboard.csv (the stack's own pose), and adds `force_eval:` to <name>.yaml:

- the sensor filtered as the paper did: a 5th-order Butterworth low-pass, 5 Hz cut-off, designed for the 800 Hz
  sample rate, run forward and backward (zero phase, scipy.signal.filtfilt);
- the estimate as a force on the wall in world axes, -R_WB f_hat (R_WB from the onboard attitude: what the
  vehicle believes), against the filtered sensor interpolated at the estimate's stamps;
- `rmse_n` [N] per axis x_W, y_W, z_W: the estimate as the controller uses it, minus the planner's tare of this
  run (the model-error wrench it measured in hover, before the contact; applied over the whole window);
  `untared_rmse_n`: the estimator's raw output; `mean_error_n`: the tared error's mean (its bias);
- the window: the mission, from its first step (5 s hover) to `done` (after the last 5 s hover) — pinned by the
  mission, not by the run's length;
- `contact_s` [s]: how long the filtered sensor saw more than 1 N; `hold_sensor_n`, `hold_estimate_n` [N]: the
  filtered sensor's and the tared estimate's means over the second half of the dwell in contact (`hold_s`);
- `hover_std_n` [N] per force axis of base_link: the estimate's standard deviation over the 10 s of hover before
  the approach (HOVER_S; the run must hover that long, converged, before its approach);
- `pose_rmse_m` (x, y, z) [m] and `pose_rmse_rad` (roll, pitch, yaw: the rotation vector of R_true^T R_onboard in
  base_link) [rad] of the onboard pose against the truth over the same window: a check of the plant's noise
  model, which is set from the paper's Table IV.

Exits 1 naming the problem when an input is missing or does not cover the window.
"""
import math
import sys

import numpy as np
import yaml
from scipy import signal

PAPER_FORCE_RMSE_N = [1.62, 0.91, 0.93]  # Table IV: fx, fy, fz
PAPER_POSE_RMSE = [0.0123, 0.0106, 0.0093, 0.058, 0.049, 0.013]  # Table IV: x y z [m], roll pitch yaw [rad]
FILTER_ORDER = 5
FILTER_CUTOFF_HZ = 5.0
SENSOR_RATE_HZ = 800.0
HOVER_S = 10.0  # [s] the hover before the approach that the estimate's noise is measured over


def fail(message):
    sys.exit("force_eval: " + message)


def read_csv(path):
    try:
        data = np.genfromtxt(path, delimiter=",", names=True)
    except OSError as e:
        fail("cannot read %s: %s" % (path, e))
    if data.size < 2:
        fail("%s has fewer than two samples" % path)
    return data


def rotation_matrices(qw, qx, qy, qz):
    """R (N x 3 x 3) of unit quaternions (w, x, y, z), body to world."""
    n = np.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    w, x, y, z = qw / n, qx / n, qy / n, qz / n
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=-2,
    )


def rotation_vectors(r):
    """The rotation vector (N x 3) of rotation matrices r (N x 3 x 3)."""
    cos_angle = np.clip((np.trace(r, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(cos_angle)
    axis = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], axis=-1)
    scale = np.where(angle > 1e-9, angle / (2.0 * np.sin(np.maximum(angle, 1e-9))), 0.5)
    return axis * scale[:, None]


def rms(a, axis=0):
    return np.sqrt(np.mean(np.square(a), axis=axis))


def step_times(results):
    """[s] the mission's start, its approach, the dwell in contact (start, end) and its end."""
    steps = (results.get("mission") or {}).get("steps") or []
    names = [s.get("step") for s in steps]
    if not steps or names[-1] != "done":
        fail("the mission did not finish (its steps: %s)" % names)
    if names[:2] != ["dwell", "approach"] or "contact" not in names:
        fail("the mission must be a hover (dwell), an approach, a contact and a dwell in it: %s" % names)
    c = names.index("contact")
    if c + 2 >= len(names) or names[c + 1] != "dwell":
        fail("the contact must be followed by a dwell in contact: %s" % names)
    t = [float(s["t_s"]) for s in steps]
    return t[0], t[1], (t[c + 1], t[c + 2]), t[-1]


def evaluate(results_dir, name, results):
    """The evaluation of run `name` whose results document (<name>.yaml, read) is `results`."""
    base = "%s/%s" % (results_dir, name)
    t0, hover_end, (hold_from, hold_to), t1 = step_times(results)
    run = read_csv(base + ".csv")
    sensor = read_csv(base + "_force_sensor.csv")
    onboard = read_csv(base + "_onboard.csv")
    for what, t in (("the sensor", sensor["t"]), ("the onboard pose", onboard["t"]), ("the estimate", run["t"])):
        if t[0] > t0 or t[-1] < t1:
            fail("%s covers %.3f .. %.3f s, not the window %.3f .. %.3f s" % (what, t[0], t[-1], t0, t1))

    # The sensor, filtered as the paper did (designed for the 800 Hz rate, zero phase).
    b, a = signal.butter(FILTER_ORDER, FILTER_CUTOFF_HZ, btype="low", fs=SENSOR_RATE_HZ)
    filtered = np.stack([signal.filtfilt(b, a, sensor[k]) for k in ("fx", "fy", "fz")], axis=-1)

    # The estimates in the window, with the onboard attitude at the same stamps.
    inside = (run["t"] >= t0) & (run["t"] <= t1)
    t = run["t"][inside]
    index = np.searchsorted(onboard["t"], t)
    index = np.clip(index, 1, len(onboard["t"]) - 1)
    index -= (t - onboard["t"][index - 1]) < (onboard["t"][index] - t)
    if np.max(np.abs(onboard["t"][index] - t)) > 2e-3:
        fail("the onboard pose has no sample within 2 ms of every estimate")
    r_onboard = rotation_matrices(*(onboard[k][index] for k in ("qw", "qx", "qy", "qz")))
    estimate_b = np.stack([run[k][inside] for k in ("est_fx", "est_fy", "est_fz")], axis=-1)
    tares = results.get("tares") or []
    bias_b = np.array(tares[0]["bias"][:3], dtype=float) if tares else np.zeros(3)
    truth = np.stack([np.interp(t, sensor["t"], filtered[:, i]) for i in range(3)], axis=-1)

    def on_wall(f_b):  # the external force on the vehicle, in world axes, as the force it applies to the wall
        return -np.einsum("nij,nj->ni", r_onboard, f_b)

    error = on_wall(estimate_b - bias_b) - truth
    untared_error = on_wall(estimate_b) - truth

    if run["t"][0] > hover_end - HOVER_S:
        fail("the run hovers %.1f s before its approach, not %.0f s" % (hover_end - run["t"][0], HOVER_S))
    hover = (run["t"] >= hover_end - HOVER_S) & (run["t"] <= hover_end)
    hover_estimate = np.stack([run[k][hover] for k in ("est_fx", "est_fy", "est_fz")], axis=-1)

    # The onboard pose against the truth (the same stamps: the plant stamps both at the measurement).
    r_true = rotation_matrices(*(run[k][inside] for k in ("qw", "qx", "qy", "qz")))
    p_true = np.stack([run[k][inside] for k in ("x", "y", "z")], axis=-1)
    p_onboard = np.stack([onboard[k][index] for k in ("x", "y", "z")], axis=-1)
    attitude_error = rotation_vectors(np.einsum("nji,njk->nik", r_true, r_onboard))

    contact = np.linalg.norm(truth, axis=1) > 1.0  # [N] the filtered sensor sees a push
    hold = (t >= 0.5 * (hold_from + hold_to)) & (t <= hold_to)  # the second half of the dwell in contact
    return {
        "window_s": [t0, t1],
        "samples": int(t.size),
        "filter": "butterworth order %d, %.1f Hz cut-off, fs %.0f Hz, filtfilt" % (
            FILTER_ORDER, FILTER_CUTOFF_HZ, SENSOR_RATE_HZ),
        "rmse_n": rms(error).tolist(),
        "untared_rmse_n": rms(untared_error).tolist(),
        "mean_error_n": np.mean(error, axis=0).tolist(),
        "tare_n": bias_b.tolist(),
        "paper_rmse_n": PAPER_FORCE_RMSE_N,
        "contact_s": float(np.count_nonzero(contact) * np.median(np.diff(t))),
        "hold_s": [0.5 * (hold_from + hold_to), hold_to],
        "hold_sensor_n": np.mean(truth[hold], axis=0).tolist(),
        "hold_estimate_n": np.mean(on_wall(estimate_b - bias_b)[hold], axis=0).tolist(),
        "hover_std_n": np.std(hover_estimate, axis=0).tolist(),
        "pose_rmse_m": rms(p_onboard - p_true).tolist(),
        "pose_rmse_rad": rms(attitude_error).tolist(),
        "paper_pose_rmse": PAPER_POSE_RMSE,
    }


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    results_dir, name = sys.argv[1:3]
    path = "%s/%s.yaml" % (results_dir, name)
    with open(path) as f:
        document = yaml.safe_load(f)
    evaluation = evaluate(results_dir, name, document)
    document.pop("force_eval", None)
    document["force_eval"] = evaluation
    with open(path, "w") as f:  # a new document, the recorder's keys first, then this evaluation
        yaml.safe_dump(document, f, sort_keys=False, default_flow_style=None, width=120)
    e = evaluation
    print("force_eval %s (estimator %s): window %.1f .. %.1f s, %.1f s in contact" % (
        name, document.get("estimator", "?"), e["window_s"][0], e["window_s"][1], e["contact_s"]))
    print("  %-26s %8s %8s %8s" % ("RMSE [N]", "fx", "fy", "fz"))
    print("  %-26s %8.2f %8.2f %8.2f" % ("hold: sensor [N]", *e["hold_sensor_n"]))
    print("  %-26s %8.2f %8.2f %8.2f" % ("hold: estimate - tare [N]", *e["hold_estimate_n"]))
    for label, values in (("estimate - tare", e["rmse_n"]), ("estimate, untared", e["untared_rmse_n"]),
                          ("paper (Table IV)", e["paper_rmse_n"]), ("mean error (tared)", e["mean_error_n"]),
                          ("hover std [N]", e["hover_std_n"])):
        print("  %-26s %8.2f %8.2f %8.2f" % (label, *values))
    print("  %-26s %8s %8s %8s %8s %8s %8s" % ("pose RMSE", "x [mm]", "y [mm]", "z [mm]", "roll", "pitch", "yaw"))
    for label, m, r in (("onboard vs truth", e["pose_rmse_m"], e["pose_rmse_rad"]),
                        ("paper (Table IV)", e["paper_pose_rmse"][:3], e["paper_pose_rmse"][3:])):
        print("  %-26s %8.1f %8.1f %8.1f %8.3f %8.3f %8.3f" % (label, *(1e3 * np.array(m)), *r))
    if not all(math.isfinite(v) for v in e["rmse_n"] + e["untared_rmse_n"]):
        fail("a non-finite RMSE")


if __name__ == "__main__":
    main()
