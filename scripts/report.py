#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Draws the figures of `make report` (PNG, matplotlib, Agg) and writes <results_dir>/index.html.

Per experiment found in the results directory (<name>.yaml and <name>.csv, the 250 Hz time series):
- figures/<name>_pose.png: position x, y, z [m] and roll, pitch, yaw [deg] (ZYX, from the quaternions, kept
  continuous) of ground truth against the controller's set point (x_sp..qz_sp, where the CSV has it) and the
  experiment's hold pose (x_ref..qz_ref), mission steps marked;
- figures/<name>_wrench.png: the onboard estimate per axis of base_link [N, N m] against the ground-truth external
  wrench and against truth + the model-error wrench (dashed: what the estimate should see).
Both shade the phases derived from the data: contact where |f_gt - f_pull| > 1 N (the ground before the take-off
or a surface) and a pull where |f_pull| > 0.5 N.

Then, where the files exist: figures/rope_pulls.png (rope_pull_1..5: the displacement along each pull, or the yaw
for a torque pull, over time side by side, with the law's end of hold), figures/tof_servoing_vault.png (the ceiling
vault in the x-z plane: the true surface, the ToF normal estimates of <name>_normals.csv if it exists, the set
points, the flown base_link and tool-tip paths), figures/push_and_slide_drawing.png (the traced <name>_drawing.csv over the mission's
path and its distance from it over time). index.html embeds the tables of scripts/demo_table.py (run with the
`make demo` arguments, restricted to the experiments found), every figure with a caption, each NDT run's
<name>_ndt_map.png as written, each experiment's status, and the experiments not found.

Exits 2 if the results directory does not exist or holds no experiment; 1 after drawing everything it could if an
input was corrupt or short (each named on stderr and in index.html).

Usage: report.py <results_dir> <experiments_dir>
"""
import glob
import html
import os
import subprocess
import sys
import time
import traceback
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
COLUMNS = ("t,x,y,z,qw,qx,qy,qz,x_ref,y_ref,z_ref,qw_ref,qx_ref,qy_ref,qz_ref,est_fx,est_fy,est_fz,est_tx,est_ty,"
           "est_tz,gt_fx,gt_fy,gt_fz,gt_tx,gt_ty,gt_tz,me_fx,me_fy,me_fz,me_tx,me_ty,me_tz,pull_fx,pull_fy,pull_fz,"
           "pull_tx,pull_ty,pull_tz").split(",")
SP_COLUMNS = "x_sp,y_sp,z_sp,qw_sp,qx_sp,qy_sp,qz_sp".split(",")  # optional: the controller's set point
NORMALS_COLUMNS = "t,px,py,pz,nx,ny,nz,true_nx,true_ny,true_nz,error_deg".split(",")
DRAWING_COLUMNS = ["t", "u", "v"]
# CSVs beside <name>.csv that are not an experiment's main time series
AUX_SUFFIXES = ("_drawing", "_normals", "_force_sensor", "_onboard")

# The tables as `make demo` prints them: the Makefile's demo target passes these lists to demo_table.py (keep in
# step with ROPE_PULLS, LAW_CHECKS, CONTACT, FORCE, the --compare pairs and ROTOR_OUT there).
TABLES = [
    ("--rope", ["rope_pull_1", "rope_pull_2", "rope_pull_3", "rope_pull_4", "rope_pull_5"], "pulls"),
    ("--law", ["law_body_translation", "law_body_rotation", "law_tool_frame"], "pulls"),
    ("--contact", ["push_and_slide", "tof_servoing", "contact_ndt", "contact_ndt_force"], None),
    ("--force", ["force_eval_1", "force_eval_2", "force_eval_1_fast", "force_eval_2_fast"], "force_eval"),
    ("--compare", ["rope_pull_3:rope_pull_3_fast", "rope_pull_5:rope_pull_5_fast"], "pulls"),
    ("--rotor-out", ["rotor_out_hover", "rotor_out_rope_pull"], "rotor_failure"),
]
GROUP_SECTION = "Rope pulls (Section VI-B)"  # index.html's section of the figure drawn from several experiments
ROPE_PULLS = ["rope_pull_1", "rope_pull_2", "rope_pull_3", "rope_pull_4", "rope_pull_5"]

CONTACT_N = 1.0  # [N] |f_gt - f_pull| above this: a contact (the ground or a surface)
PULL_N = 0.5  # [N] |f_pull| above this: a pull
PHASE_TEXT = ("shaded: contact where |f_gt - f_pull| > %.0f N (ground before take-off or a surface), "
              "pull where |f_pull| > %.1f N" % (CONTACT_N, PULL_N))
CONTACT_COLOUR, PULL_COLOUR = "tab:grey", "gold"
MAX_STEP_LABELS = 12  # a mission with more steps gets its step lines unlabelled
GIMBAL_LOCK_DEG = 3.0  # [deg] roll and yaw are not drawn within this of pitch +-90 deg
FIGSIZE, DPI = (12, 7.5), 100


class InputError(Exception):
    """A corrupt, short or missing input file: named in the message."""


def load_csv(path, required, min_rows=2):
    """The CSV as {column: array}; InputError naming the file on a missing column, a bad row or too few rows."""
    try:
        with open(path) as f:
            header = f.readline().strip().split(",")
    except OSError as e:
        raise InputError("%s: cannot read it (%s)" % (path, e.strerror))
    missing = [c for c in required if c not in header]
    if missing:
        raise InputError("%s: the header lacks the column(s) %s" % (path, ", ".join(missing)))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # an empty body: "too short" below
            data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as e:
        raise InputError("%s: corrupt (%s)" % (path, str(e).split("; use")[0].replace(" at row ", " at data row ")))
    if data.size and data.shape[1] != len(header):
        raise InputError("%s: corrupt (%d columns in the rows, %d in the header)" % (path, data.shape[1], len(header)))
    if data.shape[0] < min_rows:
        raise InputError("%s: too short (%d sample(s), at least %d needed)" % (path, data.shape[0], min_rows))
    bad = ~np.isfinite(data[:, [header.index(c) for c in required]]).all(axis=1)
    if bad.any():
        raise InputError("%s: a value that is not finite at data row %d" % (path, 1 + int(np.argmax(bad))))
    d = {c: data[:, i] for i, c in enumerate(header)}
    if np.any(np.diff(d["t"]) <= 0):
        raise InputError("%s: t does not increase at row %d" % (path, 3 + int(np.argmax(np.diff(d["t"]) <= 0))))
    return d


def load_yaml(path):
    try:
        with open(path) as f:
            y = yaml.safe_load(f)
    except (OSError, yaml.YAMLError) as e:
        raise InputError("%s: %s" % (path, e))
    if not isinstance(y, dict):
        raise InputError("%s: not a YAML mapping" % path)
    return y


# ---------------------------------------------------------------------------------------------------------------
# Kinematics


def rotations(qw, qx, qy, qz):
    """(N, 3, 3) rotation matrices of unit quaternions (normalised here)."""
    n = np.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    w, x, y, z = qw / n, qx / n, qy / n, qz / n
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], -2)


def euler_zyx_deg(R):
    """Roll, pitch, yaw [deg] (R = Rz(yaw) Ry(pitch) Rx(roll)): of the two triples of each rotation, (r, p, y) and
    (r + 180, 180 - p, y + 180), the one with the smaller |roll| + |yaw| (a vehicle pitched past 90 deg, as on the
    vault, keeps its pitch instead of flipping roll and yaw by 180 deg), then unwrapped over time. Within a few
    degrees of pitch +-90 (the gimbal lock) roll and yaw swing against each other, a property of the angles: they
    are nan within GIMBAL_LOCK_DEG of it. Returns the (N, 3) angles and whether any sample was that near."""
    roll = np.arctan2(R[:, 2, 1], R[:, 2, 2])
    pitch = np.arcsin(np.clip(-R[:, 2, 0], -1.0, 1.0))
    yaw = np.arctan2(R[:, 1, 0], R[:, 0, 0])
    a = np.stack([roll, pitch, yaw], 1)
    b = np.angle(np.exp(1j * np.stack([roll + np.pi, np.pi - pitch, yaw + np.pi], 1)))
    use_b = np.abs(b[:, 0]) + np.abs(b[:, 2]) < np.abs(a[:, 0]) + np.abs(a[:, 2]) - 1e-9
    out = np.where(use_b[:, None], b, a)
    ok = np.isfinite(out).all(axis=1)  # a set point may be nan (nothing commanded)
    out[ok] = np.unwrap(out[ok], axis=0)
    out[~ok] = np.nan
    lock = np.abs(np.cos(pitch)) < np.sin(np.radians(GIMBAL_LOCK_DEG))
    out[lock, 0] = out[lock, 2] = np.nan
    return np.degrees(out), bool(lock.any())


def rotvec(R):
    """(N, 3) rotation vectors of (N, 3, 3) rotations [rad]."""
    c = np.clip((np.trace(R, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    angle = np.arccos(c)
    v = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], 1)
    s = np.sin(angle)
    scale = np.where(s > 1e-9, angle / np.maximum(2 * s, 1e-12), 0.5)
    return v * scale[:, None]


def vec(d, prefix, names=("x", "y", "z")):
    return np.stack([d[prefix + n] for n in names], 1)


class Run:
    """One experiment's series and the phases derived from them."""

    def __init__(self, name, d, result, experiment):
        self.name, self.d, self.result, self.experiment = name, d, result or {}, experiment or {}
        self.t = d["t"]
        self.p = vec(d, "", ("x", "y", "z"))
        self.p_ref = vec(d, "", ("x_ref", "y_ref", "z_ref"))
        self.R = rotations(d["qw"], d["qx"], d["qy"], d["qz"])
        self.R_ref = rotations(d["qw_ref"], d["qx_ref"], d["qy_ref"], d["qz_ref"])
        f = ("fx", "fy", "fz", "tx", "ty", "tz")
        self.est, self.gt = vec(d, "est_", f), vec(d, "gt_", f)
        self.me, self.pull = vec(d, "me_", f), vec(d, "pull_", f)
        self.contact = np.linalg.norm(self.gt[:, :3] - self.pull[:, :3], axis=1) > CONTACT_N
        self.pulling = np.linalg.norm(self.pull[:, :3], axis=1) > PULL_N
        # the controller's set point (x_sp..qz_sp, world; nan where nothing was commanded), where recorded
        self.p_sp = self.R_sp = None
        if all(c in d for c in SP_COLUMNS):
            self.p_sp = vec(d, "", ("x_sp", "y_sp", "z_sp"))
            self.R_sp = rotations(d["qw_sp"], d["qx_sp"], d["qy_sp"], d["qz_sp"])
        self._euler = None

    def euler(self):
        """((N, 3) measured, reference and set point (or None) roll, pitch, yaw [deg], whether any was near the
        gimbal lock)."""
        if self._euler is None:
            (e, l1), (r, l2) = euler_zyx_deg(self.R), euler_zyx_deg(self.R_ref)
            sp, l3 = euler_zyx_deg(self.R_sp) if self.R_sp is not None else (None, False)
            self._euler = e, r, sp, l1 or l2 or l3
        return self._euler

    def steps(self):
        """[(t_s, step)] of the mission as the results recorded it (planner/status)."""
        m = self.result.get("mission") or {}
        return [(s["t_s"], s["step"]) for s in m.get("steps", []) if "t_s" in s and "step" in s]

    def events(self):
        """[(t_s, label, colour)]: vertical markers, a rotor failure."""
        f = self.result.get("rotor_failure")
        if isinstance(f, dict) and "at_s" in f:
            return [(f["at_s"], "rotor %s fails" % f.get("rotor", "?"), "tab:red")]
        return []


def runs_of(mask, t, bridge_s=0.0, min_s=0.0):
    """[(i0, i1)] index ranges (inclusive, exclusive) where mask holds; gaps under bridge_s joined, runs under
    min_s dropped."""
    m = np.concatenate([[False], mask, [False]]).astype(int)
    edges = np.flatnonzero(np.diff(m))
    spans = [[a, b] for a, b in zip(edges[::2], edges[1::2])]
    merged = []
    for s in spans:
        if merged and t[s[0]] - t[merged[-1][1] - 1] < bridge_s:
            merged[-1][1] = s[1]
        else:
            merged.append(s)
    return [(a, b) for a, b in merged if t[b - 1] - t[a] >= min_s]


# ---------------------------------------------------------------------------------------------------------------
# Figures


def shade(ax, run):
    """The phases behind what is drawn; called after the data (fill_between in axes coordinates would otherwise
    widen the y limits to its 0..1)."""
    lim = ax.get_ylim()
    trans = ax.get_xaxis_transform()
    ax.fill_between(run.t, 0, 1, where=run.contact, transform=trans, color=CONTACT_COLOUR, alpha=0.25, lw=0,
                    step="mid", zorder=0)
    ax.fill_between(run.t, 0, 1, where=run.pulling, transform=trans, color=PULL_COLOUR, alpha=0.30, lw=0,
                    step="mid", zorder=0)
    for ts, label, colour in run.events():
        ax.axvline(ts, color=colour, lw=1.0, ls="-.")
    ax.set_ylim(lim)


def mark_steps(ax, run, labels):
    steps = run.steps()
    labels = labels and len(steps) <= MAX_STEP_LABELS  # a long mission (NDT: 37 steps) only gets the lines
    for ts, step in steps:
        ax.axvline(ts, color="k", lw=0.6, ls=":", alpha=0.6 if labels else 0.35)
        if labels:
            ax.text(ts, 0.97, " " + step, transform=ax.get_xaxis_transform(), rotation=90, fontsize=7, ha="left",
                    va="top", color="0.25")
    if labels:
        for ts, label, colour in run.events():
            ax.text(ts, 0.97, " " + label, transform=ax.get_xaxis_transform(), rotation=90, fontsize=7,
                    color=colour, ha="left", va="top")


def phase_handles():
    return [Patch(color=CONTACT_COLOUR, alpha=0.35, label="contact (|f_gt - f_pull| > %.0f N)" % CONTACT_N),
            Patch(color=PULL_COLOUR, alpha=0.45, label="pull (|f_pull| > %.1f N)" % PULL_N)]


def finish(fig, path, handles, title):
    fig.suptitle(title, fontsize=11)
    ncol = len(handles) if len(handles) <= 4 else (len(handles) + 1) // 2
    fig.legend(handles=handles, loc="lower center", ncol=ncol, fontsize=8, frameon=False)
    top = 1.0 - 0.17 * (title.count("\n") + 1) / fig.get_size_inches()[1] - 0.01  # ~0.17 in per line of title
    fig.tight_layout(rect=(0, 0.03 if ncol == len(handles) else 0.06, 1, top))
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def pose_figure(run, path):
    rpy, rpy_ref, rpy_sp, lock = run.euler()
    fig, axes = plt.subplots(3, 2, figsize=FIGSIZE, sharex=True)
    mission = bool(run.steps())
    since = float(run.result.get("measure_from_s", 0.0) or 0.0)
    window = run.t >= since
    has_sp = run.p_sp is not None
    # the errors in the titles: against the set point where recorded, else against the hold pose (not for a
    # mission: its hold pose is left at the first update)
    target = (run.p_sp, rpy_sp, "sp") if has_sp else (None, None, None) if mission else (run.p_ref, rpy_ref, "ref")
    for col, (series, refs, sps, unit, names, colour, min_span) in enumerate((
            (run.p, run.p_ref, run.p_sp, "m", ("x_W", "y_W", "z_W"), "tab:blue", 0.05),
            (rpy, rpy_ref, rpy_sp, "deg", ("roll", "pitch", "yaw"), "tab:red", 2.0))):
        for i, n in enumerate(names):
            ax = axes[i, col]
            ax.plot(run.t, refs[:, i], color="0.4" if has_sp else "k", ls="--", lw=1.0)
            if has_sp:
                ax.plot(run.t, sps[:, i], color="k", lw=0.9)
            ax.plot(run.t, series[:, i], color=colour, lw=1.2)
            _pad_ylim(ax, min_span)
            shade(ax, run)
            mark_steps(ax, run, i == 0)
            ax.set_ylabel("%s [%s]" % (n, unit))
            title = n if col == 0 else "%s (ZYX)" % n
            goal = target[col] if target[0] is not None else None
            if goal is not None:
                err = series[window, i] - goal[window, i]
                err = err[np.isfinite(err)]
                if err.size:
                    fmt = "%+.3f" if col == 0 else "%+.2f"
                    title += (" - %s (t >= %.1f s): mean " + fmt + ", max |.| " + fmt.replace("+", "") + " %s") % (
                        target[2], since, err.mean(), np.abs(err).max(), unit)
            ax.set_title(title, fontsize=9)
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    handles = [Line2D([], [], color="tab:blue", label="position (ground truth)"),
               Line2D([], [], color="tab:red", label="attitude (ground truth)")]
    if has_sp:
        handles += [Line2D([], [], color="k", lw=0.9, label="set point (x_sp..qz_sp: the controller's reference)"),
                    Line2D([], [], color="0.4", ls="--", label="hold pose (x_ref..qz_ref)")]
    else:
        handles.append(Line2D([], [], color="k", ls="--", label=(
            "reference: x_ref..qz_ref, the hold pose (the CSV has no set points)" if mission
            else "reference: x_ref..qz_ref, the hold pose (not the shaped take-off)")))
    lock_note = "; roll and yaw not drawn within %.0f deg of pitch +-90 (gimbal lock)" % GIMBAL_LOCK_DEG if lock else ""
    finish(fig, path, handles + phase_handles(),
           "%s: pose of base_link in world%s%s\n%s" % (
               run.name, "; the mission's %d steps dotted" % len(run.steps()) if mission else "", lock_note,
               PHASE_TEXT))


def _pad_ylim(ax, min_span):
    lo, hi = ax.get_ylim()
    if hi - lo < min_span:
        c = 0.5 * (lo + hi)
        ax.set_ylim(c - min_span / 2, c + min_span / 2)


def wrench_figure(run, path):
    fig, axes = plt.subplots(3, 2, figsize=FIGSIZE, sharex=True)
    names = ("fx", "fy", "fz", "tx", "ty", "tz")
    expected = run.gt + run.me
    rmse = run.result.get("estimate_rmse")
    # the limits leave out the ground before a take-off (it carries the weight) and the 0.1 % extremes of each
    # series (a touch's impact lasts a few samples); what they clip is named in the axis
    ground = np.zeros_like(run.contact)
    spans = runs_of(run.contact, run.t, bridge_s=0.1)
    if spans and spans[0][0] == 0 and run.experiment.get("start") == "ground":
        ground[spans[0][0]:spans[0][1]] = True
    keep = ~ground if (~ground).sum() >= 2 else np.ones_like(ground)
    for k, n in enumerate(names):
        ax = axes[k % 3, k // 3]
        unit = "N" if k < 3 else "N m"
        series = (("gt", run.gt[:, k]), ("gt + me", expected[:, k]), ("est", run.est[:, k]))
        ax.plot(run.t, run.gt[:, k], color="tab:orange", lw=1.0)
        ax.plot(run.t, expected[:, k], color="tab:green", lw=1.2, ls="--")
        ax.plot(run.t, run.est[:, k], color="tab:blue", lw=1.0)
        ax.set_ylabel("%s [%s]" % (n, unit))
        title = n
        if isinstance(rmse, list) and len(rmse) == 6:
            title += ": estimate RMSE vs gt + model error %.3f %s (from t = %.1f s)" % (
                rmse[k], unit, run.result.get("measure_from_s", 0.0))
        ax.set_title(title, fontsize=9)
        lo = min(np.percentile(v[keep], 0.1) for _, v in series)
        hi = max(np.percentile(v[keep], 99.9) for _, v in series)
        span = max(hi - lo, 0.5 if k < 3 else 0.05)
        c = 0.5 * (lo + hi)
        lo, hi = c - 0.55 * span, c + 0.55 * span
        off = []
        for label, v in series:
            out = ((v < lo) | (v > hi)) & keep  # the ground before the take-off is said once, in the title
            if out.any():
                j = int(np.argmax(np.abs(v - c) * out))
                off.append("%s %+.1f %s at %.2f s" % (label, v[j], unit, run.t[j]))
        if off:  # room below the data for the note
            ax.text(0.99, 0.02, "off scale: " + "; ".join(off), transform=ax.transAxes, fontsize=7, ha="right",
                    va="bottom", color="0.3")
            lo -= 0.15 * (hi - lo)
        ax.set_ylim(lo, hi)
        shade(ax, run)
        mark_steps(ax, run, k % 3 == 0)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    handles = [Line2D([], [], color="tab:blue", label="estimate (onboard)"),
               Line2D([], [], color="tab:orange", label="ground truth (gt)"),
               Line2D([], [], color="tab:green", ls="--", label="gt + model error (me): what the estimate should see")]
    notes = []
    if ground.any():
        notes.append("the ground's reaction before the take-off (t < %.1f s) is off scale" % run.t[spans[0][1] - 1])
    if run.experiment.get("estimation") == "onboard":
        notes.append("onboard estimation: the estimate also carries m g times the onboard attitude's error (a few N "
                     "on x, y), which gt + me does not")
    finish(fig, path, handles + phase_handles(),
           "%s: external wrench in base_link at O_b\n%s%s" % (
               run.name, "".join(n + "\n" for n in notes), PHASE_TEXT))


def pull_kinds(run):
    """[(i0, i1, kind, direction_W)]: the pulls found in the data (|f_pull| > PULL_N, gaps under 0.3 s bridged),
    kind "force" or "yaw" (the experiment's sequence if it has as many entries, else |tau_z| > 0.25 N m)."""
    spans = runs_of(run.pulling, run.t, bridge_s=0.3, min_s=0.2)
    seq = ((run.experiment.get("pulls") or {}).get("sequence")) or []
    out = []
    for k, (a, b) in enumerate(spans):
        if len(seq) == len(spans):
            kind = "yaw" if seq[k].get("yaw_torque_nm") else "force"
        else:
            kind = "yaw" if abs(np.mean(run.pull[a:b, 5])) > 0.25 else "force"
        f_w = np.einsum("nij,nj->ni", run.R[a:b], run.pull[a:b, :3]).mean(axis=0)
        sign = np.sign(np.mean(run.pull[a:b, 5])) or 1.0
        out.append((a, b, kind, f_w / np.linalg.norm(f_w), sign))
    return out


def rope_pulls_figure(runs, path):
    fig, axes = plt.subplots(1, len(runs), figsize=(4.0 * len(runs), 5.5), squeeze=False)
    for ax, run in zip(axes[0], runs):
        pulls = pull_kinds(run)
        result_pulls = run.result.get("pulls") or []
        ramp = float((run.experiment.get("pulls") or {}).get("ramp_s", 0.0))
        kinds = [k for _, _, k, _, _ in pulls]
        yaw_err = rotvec(np.einsum("nji,njk->nik", run.R_ref, run.R))[:, 2]
        twin = None
        for kind in dict.fromkeys(kinds):
            target = ax if kind == kinds[0] else (twin or ax.twinx())
            if target is not ax:
                twin = target
            forces = [p for p in pulls if p[2] == "force"]
            if kind == "force":
                # along the direction of the last force pull begun (the first before it), in world
                along = np.empty_like(run.t)
                for j, (a, b, _, dw, _) in enumerate(forces):
                    start = 0 if j == 0 else a
                    along[start:] = (run.p[start:] - run.p_ref[start:]) @ dw
                target.plot(run.t, along, color="tab:blue", lw=1.2)
                target.set_ylabel("displacement along the pull [m]", color="tab:blue")
            else:
                sign = next(s for _, _, k, _, s in pulls if k == "yaw")
                target.plot(run.t, sign * yaw_err, color="tab:purple", lw=1.2)
                target.set_ylabel("yaw about z_b, signed with the torque [rad]", color="tab:purple")
        for j, (a, b, kind, _, _) in enumerate(pulls):
            if j >= len(result_pulls):
                break
            p = result_pulls[j]
            law = p.get("law_end_hold_yaw_rad" if kind == "yaw" else "law_end_hold_along_pull_m")
            if law is None:
                continue
            end = run.t[b - 1] - ramp
            target = ax if kind == kinds[0] else twin
            target.plot([end - 1.0, end], [law, law], color="k", lw=2.5, ls="-", solid_capstyle="butt")
        shade(ax, run)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        desc = ", ".join(("%.0f N m yaw" % p["yaw_torque_nm"]) if p.get("yaw_torque_nm")
                         else ("%.0f N" % max(abs(v) for v in p.get("force_n", [0])))
                         for p in result_pulls)
        ax.set_title("%s (preset %s)\n%s" % (run.name, run.result.get("preset", "?"), desc), fontsize=9)
    handles = [Line2D([], [], color="tab:blue", label="translation along the pull (ground truth, world)"),
               Line2D([], [], color="tab:purple", label="yaw (rotation vector of R_ref^T R, z)"),
               Line2D([], [], color="k", lw=2.5, label="the law's end of hold (K~^-1 M~^-1 tau_e; last 1 s of hold)")]
    finish(fig, path, handles + phase_handles(),
           "Rope pulls (Section VI-B): the response along each pull; pulls found where |f_pull| > %.1f N" % PULL_N)


def tool_tip(run, experiments_dir, pose=None):
    """((N, 3) the tool tip in world from vehicle.yaml's tool length and the experiment's arm pitch, the length),
    or None; of the flown pose, or of pose = (p, R) (e.g. the set point)."""
    try:
        vehicle = load_yaml(os.path.join(os.path.dirname(os.path.abspath(experiments_dir)), "vehicle.yaml"))
        length = float(vehicle["tool"]["length_m"])
        phi = np.radians(float(run.experiment["arm_pitch_deg"]))
    except (InputError, KeyError, TypeError, ValueError):
        return None
    z_t = np.array([np.sin(phi), 0.0, -np.cos(phi)])  # declined from -z_b toward +x_b
    p, R = pose if pose is not None else (run.p, run.R)
    return p + length * np.einsum("nij,j->ni", R, z_t), length


def vault_figure(run, experiments_dir, normals, normals_note, path):
    """Left the whole flight, right a zoom on the contact (and the normal estimates) in the x-z plane."""
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(15, 7.5), gridspec_kw={"width_ratios": [1, 1]})
    cyl = ((run.experiment.get("evaluation") or {}).get("surface_cylinder")) or {}
    tip = tool_tip(run, experiments_dir)
    pts = tip[0] if tip else None
    xs = [run.p[:, 0]] + ([pts[:, 0]] if tip else [])
    x_lo, x_hi = min(np.min(x) for x in xs) - 0.4, max(np.max(x) for x in xs) + 0.4
    notes = []
    axis = np.asarray(cyl.get("axis_direction", [0, 0, 0]), float)
    surface = None
    if cyl and np.linalg.norm(axis) > 0 and abs(abs(axis[1]) - np.linalg.norm(axis)) < 1e-9:
        c, r = np.asarray(cyl["axis_point_m"], float), float(cyl["radius_m"])
        xx = np.linspace(max(x_lo, c[0] - r), min(x_hi, c[0] + r), 600)
        surface = (xx, c[2] - np.sqrt(np.maximum(r * r - (xx - c[0]) ** 2, 0.0)), r)
    else:
        notes.append("no surface_cylinder along y_W in the experiment file: surface not drawn")
    in_contact = run.contact if tip else None
    sp_tip = None
    if run.p_sp is not None and tip:
        sp_tip = tool_tip(run, experiments_dir, (run.p_sp, run.R_sp))[0]
    for a in (ax, zoom):
        if surface:
            xx, zz, r = surface
            a.fill_between(xx, zz, zz + 0.15, color="tan", alpha=0.5, lw=0)
            a.plot(xx, zz, color="saddlebrown", lw=2.0, label="vault surface (cylinder r = %.1f m, axis along y_W)" % r)
        a.plot(run.p[:, 0], run.p[:, 2], color="tab:blue", lw=1.0, label="base_link, flown (ground truth)")
        if tip:
            a.plot(pts[:, 0], pts[:, 2], color="tab:cyan", lw=1.0,
                   label="tool tip (%.2f m along z_t, phi_t %.0f deg)" % (tip[1], run.experiment["arm_pitch_deg"]))
            a.plot(pts[:, 0], np.where(in_contact, pts[:, 2], np.nan), color="k", lw=2.5,
                   label="tool tip in contact (|f_gt - f_pull| > %.0f N)" % CONTACT_N)
        if run.p_sp is not None:
            a.plot(run.p_sp[:, 0], run.p_sp[:, 2], color="k", ls="--", lw=1.0,
                   label="base_link set point (x_sp, z_sp: the controller's)")
            if sp_tip is not None:
                a.plot(sp_tip[:, 0], sp_tip[:, 2], color="tab:purple", ls="--", lw=1.0,
                       label="tool tip at the set point (the planner puts it behind the surface in contact)")
        elif np.ptp(run.p_ref[:, [0, 2]], axis=0).max() < 1e-6:
            a.plot(run.p_ref[0, 0], run.p_ref[0, 2], "kx", ms=10, mew=2,
                   label="reference (x_ref, z_ref: constant, the hold pose; no set points in the CSV)")
        else:
            a.plot(run.p_ref[:, 0], run.p_ref[:, 2], "k--", lw=1.2, label="reference (x_ref, z_ref)")
        a.set_aspect("equal", adjustable="datalim")
        a.set_xlabel("x_W [m]")
        a.set_ylabel("z_W [m]")
        a.grid(alpha=0.3)
    if run.p_sp is None and np.ptp(run.p_ref[:, [0, 2]], axis=0).max() < 1e-6:
        notes.append("the CSV's reference is the constant hold pose, not the planner's set points")
    for ts, step in run.steps():
        i = min(np.searchsorted(run.t, ts), len(run.t) - 1)
        ax.plot(run.p[i, 0], run.p[i, 2], "o", color="tab:blue", ms=4)
        ax.annotate(step, (run.p[i, 0], run.p[i, 2]), textcoords="offset points", xytext=(5, -10), fontsize=8)
    # the zoom: the tip in contact and the normal estimates, 0.15 m around
    box = []
    if tip and in_contact.any():
        box.append(pts[in_contact][:, [0, 2]])
    if normals is not None:
        box.append(np.stack([normals["px"], normals["pz"]], 1))
    if normals is not None:
        n = len(normals["t"])
        # spread along the surface (most estimates are of the static contact before the line), 30 at most
        s_along = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(normals["px"]), np.diff(normals["pz"])))])
        if s_along[-1] > 0.02:
            idx = np.unique(np.searchsorted(s_along, np.linspace(0, s_along[-1], 30)).clip(0, n - 1))
        else:
            idx = np.unique(np.linspace(0, n - 1, min(n, 30)).round().astype(int))
        length = 0.12  # [m] drawn length of a unit normal
        zoom.quiver(normals["px"][idx], normals["pz"][idx], normals["true_nx"][idx], normals["true_nz"][idx],
                    color="0.55", angles="xy", scale_units="xy", scale=1 / length, width=0.006, zorder=3,
                    label="true normal at the estimate's point")
        q = zoom.quiver(normals["px"][idx], normals["pz"][idx], normals["nx"][idx], normals["nz"][idx],
                        normals["error_deg"][idx], cmap="plasma", angles="xy", scale_units="xy", scale=1 / length,
                        width=0.003, zorder=4, label="ToF normal estimate (%d of %d drawn)" % (len(idx), n))
        cb = fig.colorbar(q, ax=zoom, shrink=0.7)
        cb.set_label("normal estimate error (error_deg) [deg]")
        box.append(np.stack([normals["px"] + length * normals["nx"], normals["pz"] + length * normals["nz"]], 1))
        notes.append("%d ToF normal estimates (contact to retreat): mean error %.2f deg, worst %.2f deg" % (
            n, np.mean(normals["error_deg"]), np.max(normals["error_deg"])))
    else:
        notes.append(normals_note)
    if box:
        b = np.concatenate(box)
        zoom.set_xlim(b[:, 0].min() - 0.15, b[:, 0].max() + 0.15)
        zoom.set_ylim(b[:, 1].min() - 0.15, b[:, 1].max() + 0.15)
        zoom.set_title("zoom on the contact", fontsize=10)
    else:
        zoom.set_title("zoom: no contact found (|f_gt - f_pull| > %.0f N nowhere)" % CONTACT_N, fontsize=10)
    ax.set_title("the whole flight, mission steps marked on base_link", fontsize=10)
    handles, labels = zoom.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)
    s = run.result.get("servoing") or {}
    if s.get("slid"):
        notes.append("traced %.3f m in contact at %.3f m/s (paper: 0.53 m at 0.17 m/s)" % (s["traced_m"],
                                                                                          s["mean_speed_m_s"]))
    fig.suptitle("%s: side view of the vault (x-z plane, looking along +y_W)\n%s" % (run.name, "; ".join(notes)),
                 fontsize=10)
    fig.tight_layout(rect=(0, 0.09, 1, 0.93))
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def polyline_distance(points, line):
    """(N,) distance of each point from the polyline (M, 2)."""
    a, b = line[:-1], line[1:]
    ab = b - a
    ap = points[:, None, :] - a[None]
    s = np.clip(np.einsum("nmk,mk->nm", ap, ab) / np.maximum(np.einsum("mk,mk->m", ab, ab), 1e-18), 0.0, 1.0)
    closest = a[None] + s[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1)


def drawing_reference(run):
    """(M, 2) the path in the surface plane [m]: the results' contact.drawing_reference_t_m, else the mission's
    path step points_t_m."""
    ref = (run.result.get("contact") or {}).get("drawing_reference_t_m")
    if not ref:
        for s in run.experiment.get("mission") or []:
            if s.get("step") == "path":
                ref = s.get("points_t_m")
                break
    return np.asarray(ref, float) if ref else None


def plane_view(run, drawing, experiments_dir):
    """How to draw (u, v) as seen from the vehicle (looking into the surface along -n, world up is up): (swap,
    flip_h, flip_v, u_name, v_name), from an affine fit of the tool tip in world to the trace (u, v are the tip in
    x_t, y_t of the ideal contact frame); None without the tip or a normal, or if the fit is not a plane's axes."""
    tip = tool_tip(run, experiments_dir)
    n = ((run.experiment.get("evaluation") or {}).get("surface_normal"))
    if tip is None or n is None or len(drawing["t"]) < 10:
        return None
    pts = np.stack([np.interp(drawing["t"], run.t, tip[0][:, i]) for i in range(3)], 1)
    A = np.stack([drawing["u"], drawing["v"], np.ones_like(drawing["u"])], 1)
    coef = np.linalg.lstsq(A, pts, rcond=None)[0][:2]  # (2, 3): d world / d (u, v)
    if np.any(np.abs(np.linalg.norm(coef, axis=1) - 1.0) > 0.2):
        return None
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(-np.asarray(n, float), up)
    if np.linalg.norm(right) < 0.5:  # a floor or ceiling: no "up" in its plane
        return None
    right /= np.linalg.norm(right)
    swap = abs(coef[1] @ up) > abs(coef[0] @ up)  # v runs vertically: u is drawn horizontally
    vertical, horizontal = (coef[1], coef[0]) if swap else (coef[0], coef[1])

    def name(c):
        i = int(np.argmax(np.abs(c)))
        return " (%s%s_W)" % ("+" if c[i] > 0 else "-", "xyz"[i]) if abs(c[i]) > 0.9 else ""

    return swap, horizontal @ right < 0, vertical @ up < 0, name(coef[0]), name(coef[1])


def drawing_figure(run, drawing, experiments_dir, path):
    ref = drawing_reference(run)
    view = plane_view(run, drawing, experiments_dir)
    swap, flip_h, flip_v, u_name, v_name = view or (False, False, False, "", "")
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(13, 6), gridspec_kw={"width_ratios": [1.1, 1]})
    uv = np.stack([drawing["u"], drawing["v"]], 1)
    h, v = (0, 1) if swap else (1, 0)  # columns drawn horizontally, vertically
    if ref is not None:
        ax.plot(ref[:, h], ref[:, v], "k--", lw=1.5, marker=".", ms=5, label="reference (the mission's path)")
    sc = ax.scatter(uv[:, h], uv[:, v], c=drawing["t"], s=3, cmap="viridis", label="tool tip, traced (ground truth)")
    ax.plot(uv[0, h], uv[0, v], "go", ms=7, label="start of the trace")
    ax.plot(uv[-1, h], uv[-1, v], "rs", ms=7, label="end of the trace")
    cb = fig.colorbar(sc, ax=ax, shrink=0.8)
    cb.set_label("t [s]")
    ax.set_aspect("equal", adjustable="datalim")
    labels = ("u = x_t in the board plane%s [m]" % u_name, "v = y_t in the board plane%s [m]" % v_name)
    ax.set_xlabel(labels[h] + (", axis reversed" if flip_h else ""))
    ax.set_ylabel(labels[v] + (", axis reversed" if flip_v else ""))
    if flip_h:
        ax.invert_xaxis()
    if flip_v:
        ax.invert_yaxis()
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title("trace over the reference, %s" % (
        "as seen from the vehicle (world up is up)" if view else "in the tool's (x_t, y_t)"), fontsize=10)
    c = run.result.get("contact") or {}
    if ref is not None:
        dist = polyline_distance(uv, ref)
        ax2.plot(drawing["t"], 1e3 * dist, color="tab:blue", lw=1.0, label="distance from the reference path")
        rms = np.sqrt(np.mean(dist ** 2))
        ax2.axhline(1e3 * rms, color="tab:blue", ls="--", lw=1.0, label="RMS %.1f mm (here)" % (1e3 * rms))
        if "drawing_rms_m" in c:
            ax2.axhline(1e3 * c["drawing_rms_m"], color="k", ls=":", lw=1.0,
                        label="RMS %.1f mm (results' contact.drawing_rms_m)" % (1e3 * c["drawing_rms_m"]))
        ax2.axhline(20.0, color="tab:red", lw=1.0, label="issue 11 bound: 20 mm RMS")
        ax2.set_ylim(bottom=0)
        ax2.legend(fontsize=8)
    else:
        ax2.text(0.5, 0.5, "no reference path (no contact.drawing_reference_t_m, no path step)", ha="center",
                 transform=ax2.transAxes)
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("distance in the board plane [mm]")
    ax2.grid(alpha=0.3)
    ax2.set_title("tip's distance from the path over the drawing", fontsize=10)
    title = "%s: the whiteboard drawing (%s_drawing.csv)" % (run.name, run.name)
    if c.get("drawn"):
        title += "; contact kept %.1f %%, push %.2f N (law %.2f N)" % (100 * c["kept_fraction"],
                                                                     c["mean_normal_force_n"], c["law_force_n"])
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------------------------
# The page


def demo_tables(results_dir, experiments_dir, results):
    """demo_table.py's stdout (as `make demo` runs it, restricted to the experiments whose results carry the
    section's block), the sections left out with why, and an error message or None."""
    args, skipped = [], []
    for flag, names, key in TABLES:
        present = []
        for n in names:
            parts = n.split(":")
            missing = [p for p in parts if p not in results]
            if missing:
                skipped.append("%s %s: %s not found" % (flag, n, ", ".join(missing)))
            elif key and any(key not in results[p] or not results[p][key] for p in parts):
                skipped.append("%s %s: no `%s:` in the results%s" % (
                    flag, n, key, " (scripts/force_eval.py not run)" if key == "force_eval" else ""))
            else:
                present.append(n)
        if present:
            args += [flag] + present
    if not args:
        return "", skipped, None
    cmd = [sys.executable, os.path.join(HERE, "demo_table.py"), results_dir, experiments_dir] + args
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)
    if p.returncode != 0:
        tail = p.stderr.strip().splitlines()[-1:] or ["exit %d" % p.returncode]
        return p.stdout, skipped, "demo_table.py failed (%s): %s" % (" ".join(cmd[1:]), tail[0])
    return p.stdout, skipped, None


def esc(s):
    return html.escape(str(s))


def write_index(results_dir, path, tables, skipped, table_error, rows, figures, not_found, absent, errors, runtime):
    h = ["<!DOCTYPE html>", "<html><head><meta charset=\"utf-8\"><title>omav_inspection: results</title>",
         "<style>body{font-family:sans-serif;max-width:1300px;margin:auto;padding:1em}"
         "pre{background:#f4f4f4;padding:0.6em;overflow-x:auto;font-size:12px}"
         "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;padding:3px 6px;text-align:left}"
         "figure{margin:1em 0}figcaption{font-size:13px;color:#333}img{max-width:100%;border:1px solid #ddd}"
         ".bad{color:#b00}.ok{color:#070}</style></head><body>",
         "<h1>omav_inspection: results</h1>",
         "<p>%s, drawn by scripts/report.py in %.1f s (%s).</p>" % (
             esc(os.path.abspath(results_dir)), runtime, esc(time.strftime("%Y-%m-%d %H:%M:%S")))]
    if errors:
        h.append("<h2 class=\"bad\">Problems</h2><ul>")
        h += ["<li class=\"bad\">%s</li>" % esc(e) for e in errors]
        h.append("</ul>")
    h.append("<h2>Experiments</h2><table><tr><th>experiment</th><th>status (&lt;name&gt;.status)</th>"
             "<th>mission</th><th>missed lockstep steps</th><th>figures</th></tr>")
    for name, status, mission, missed, figs, paper in rows:
        cls = "ok" if status.startswith("ok") else "bad"
        links = " ".join("<a href=\"#%s\">%s</a>" % (esc(f), esc(os.path.basename(f))) for f in figs)
        h.append("<tr><td><a href=\"#%s\">%s</a></td><td class=\"%s\">%s</td><td>%s</td><td>%s</td><td>%s</td>"
                 "</tr>" % (esc(name), esc(name), cls, esc(status), esc(mission), esc(missed), links))
    h.append("</table>")
    if not_found:
        h.append("<p>Not found in this results directory (the experiments directory has them): %s.</p>"
                 % esc(", ".join(not_found)))
    if absent:
        h.append("<p>Files not found for the experiments above:</p><ul>%s</ul>"
                 % "".join("<li>%s</li>" % esc(a) for a in absent))
    h.append("<h2>Tables (scripts/demo_table.py)</h2>")
    if table_error:
        h.append("<p class=\"bad\">%s</p>" % esc(table_error))
    h.append("<pre>%s</pre>" % esc(tables) if tables else "<p>No table: none of its experiments were found.</p>")
    if skipped:
        h.append("<p>Left out of the tables:</p><ul>%s</ul>" % "".join("<li>%s</li>" % esc(s) for s in skipped))
    h.append("<h2>Figures</h2>")
    sections = [GROUP_SECTION] + [r[0] for r in rows]
    papers = {r[0]: (r[1], r[5]) for r in rows}
    for section in sections:
        own = [(rel, caption) for rel, caption, sec in figures if sec == section]
        if not own:
            continue
        h.append("<h3 id=\"%s\">%s</h3>" % (esc(section), esc(section)))
        if section in papers:
            status, paper = papers[section]
            h.append("<p>status: <span class=\"%s\">%s</span>%s</p>" % (
                "ok" if status.startswith("ok") else "bad", esc(status),
                "; paper: %s" % esc(paper) if paper else ""))
        for rel, caption in own:
            h.append("<figure id=\"%s\"><a href=\"%s\"><img src=\"%s\" alt=\"%s\"></a><figcaption>%s"
                     "</figcaption></figure>" % (esc(rel), esc(rel), esc(rel), esc(os.path.basename(rel)),
                                                 esc(caption)))
    h.append("</body></html>")
    with open(path, "w") as f:
        f.write("\n".join(h) + "\n")


def experiment_names(results_dir):
    """Names of the main time series in results_dir: <name>.csv whose header starts with t,x,y,z, or a
    <name>.yaml with an `experiment:` key."""
    names = set()
    for path in glob.glob(os.path.join(results_dir, "*.csv")):
        stem = os.path.basename(path)[:-4]
        if stem.endswith(AUX_SUFFIXES):
            continue
        try:
            with open(path) as f:
                head = f.readline()
        except OSError:
            head = ""
        if head.startswith("t,x,y,z,") or os.path.exists(os.path.join(results_dir, stem + ".yaml")):
            names.add(stem)
    for path in glob.glob(os.path.join(results_dir, "*.yaml")):
        stem = os.path.basename(path)[:-5]
        try:
            with open(path) as f:
                if any(line.startswith("experiment:") for line in f):
                    names.add(stem)
        except OSError:
            pass
    return sorted(names)


def main():
    if len(sys.argv) != 3:
        sys.stderr.write(__doc__.strip().splitlines()[-1] + "\n")
        return 2
    results_dir, experiments_dir = sys.argv[1], sys.argv[2]
    started = time.time()
    if not os.path.isdir(results_dir):
        sys.stderr.write("report.py: the results directory %s does not exist (run `make demo` first)\n" % results_dir)
        return 2
    names = experiment_names(results_dir)
    order = [n for _, group, _ in TABLES for pair in group for n in pair.split(":")]
    names.sort(key=lambda n: (order.index(n) if n in order else len(order), n))  # as `make demo` runs them
    if not names:
        sys.stderr.write("report.py: %s holds no experiment (no <name>.csv / <name>.yaml; run `make demo`)\n"
                         % results_dir)
        return 2
    fig_dir = os.path.join(results_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    for stale in glob.glob(os.path.join(fig_dir, "*.png")):  # figures/ is this report's: none left from an earlier one
        os.remove(stale)
    configured = sorted(os.path.basename(p)[:-5] for p in glob.glob(os.path.join(experiments_dir, "*.yaml")))
    errors, absent, rows, figures, results, runs = [], [], [], [], {}, {}
    row = {}

    def problem(msg):
        errors.append(msg)
        sys.stderr.write("report.py: %s\n" % msg)

    def draw(rel, caption, owners, fn, *args):
        """fn(*args, path) into results_dir/rel; a failure is named and the others are still drawn."""
        path = os.path.join(results_dir, rel)
        try:
            fn(*args, path)
        except Exception as e:  # noqa: BLE001 (data this script did not foresee must not stop the report)
            plt.close("all")
            if os.path.exists(path):
                os.remove(path)  # no stale figure from an earlier report
            if not isinstance(e, InputError):
                traceback.print_exc()
            problem("%s: not drawn (%s)" % (rel, e if isinstance(e, InputError) else "%s: %s" % (type(e).__name__, e)))
            return
        figures.append((rel, caption, owners[0] if len(owners) == 1 else GROUP_SECTION))
        for o in owners:
            row[o][4].append(rel)

    for name in names:
        try:
            with open(os.path.join(results_dir, name + ".status")) as f:
                status = f.read().strip() or "(empty status file)"
        except OSError:
            status = "no status file"
        row[name] = [name, status, "", "?", [], ""]
        rows.append(row[name])
        experiment = None
        exp_path = os.path.join(experiments_dir, name + ".yaml")
        if os.path.exists(exp_path):
            try:
                experiment = load_yaml(exp_path)
            except InputError as e:
                problem(str(e))
        result = None
        res_path = os.path.join(results_dir, name + ".yaml")
        if os.path.exists(res_path):
            try:
                result = results[name] = load_yaml(res_path)
            except InputError as e:
                problem(str(e))
        else:
            absent.append("%s.yaml (the run wrote no metrics)" % name)
        r = result or {}
        m = r.get("mission") or {}
        row[name][2] = ("done" if m.get("done") else "ended in %s (not done)" % m.get("final_step", "?")) if m else ""
        row[name][5] = (experiment or {}).get("paper", "")
        row[name][3] = r.get("missed_lockstep_steps", "?")
        csv_path = os.path.join(results_dir, name + ".csv")
        if not os.path.exists(csv_path):
            absent.append("%s.csv (no time series: no pose or wrench figure)" % name)
        else:
            try:
                run = runs[name] = Run(name, load_csv(csv_path, COLUMNS), result, experiment)
            except InputError as e:
                problem(str(e))
                run = None
            if run is not None:
                ref = "x_sp..qz_sp, the controller's set point" if run.p_sp is not None else \
                    "x_ref..qz_ref, the hold pose: the CSV has no set point"
                draw("figures/%s_pose.png" % name,
                     "%s: pose of base_link (ground truth) against the reference (%s): position [m], ZYX roll, "
                     "pitch, yaw [deg]; contact and pull phases shaded, mission steps dotted." % (name, ref),
                     [name], pose_figure, run)
                draw("figures/%s_wrench.png" % name,
                     "%s: the onboard wrench estimate in base_link against ground truth and ground truth + model "
                     "error (dashed) [N, N m]; contact and pull phases shaded." % name, [name], wrench_figure, run)
        ndt_png = "%s_ndt_map.png" % name
        if os.path.exists(os.path.join(results_dir, ndt_png)):
            row[name][4].append(ndt_png)
            figures.append((ndt_png, "%s: the onboard NDT potential map (ndt/map), as the run saved it." % name, name))
        elif isinstance(r.get("ndt"), dict):
            absent.append("%s (the results' ndt: block names %s)" % (ndt_png, r["ndt"].get("map_png", "?")))

    present_pulls = [runs[n] for n in ROPE_PULLS if n in runs]
    if present_pulls:
        draw("figures/rope_pulls.png",
             "Rope pulls %s: translation along each pull [m] (or yaw for a torque pull [rad]) from the reference over "
             "time, the law's end of hold as a bar; pulls shaded where |f_pull| > %.1f N."
             % (", ".join(r.name for r in present_pulls), PULL_N),
             [r.name for r in present_pulls], rope_pulls_figure, present_pulls)
    if "tof_servoing" in runs:
        normals, note = None, None
        n_path = os.path.join(results_dir, "tof_servoing_normals.csv")
        if os.path.exists(n_path):
            try:
                normals = load_csv(n_path, NORMALS_COLUMNS, min_rows=1)
            except InputError as e:
                problem(str(e))
                note = "normals not drawn: tof_servoing_normals.csv unreadable"
        else:
            note = "normals not drawn: no tof_servoing_normals.csv in the results"
            absent.append("tof_servoing_normals.csv (the vault figure is drawn without the normal estimates)")
        draw("figures/tof_servoing_vault.png",
             "tof_servoing: the vault in the x-z plane [m]: the true surface, the flown base_link and tool-tip paths "
             "(the tip in contact bold), the set points or reference, %s." % (
                 "the ToF normal estimates (coloured by their error) against the true normals"
                 if normals is not None else note),
             ["tof_servoing"], vault_figure, runs["tof_servoing"], experiments_dir, normals, note)
    if "push_and_slide" in runs:
        d_path = os.path.join(results_dir, "push_and_slide_drawing.csv")
        if not os.path.exists(d_path):
            absent.append("push_and_slide_drawing.csv (no drawing figure)")
        else:
            try:
                drawing = load_csv(d_path, DRAWING_COLUMNS)
            except InputError as e:
                problem(str(e))
                drawing = None
            if drawing is not None:
                draw("figures/push_and_slide_drawing.png",
                     "push_and_slide: the tool tip's trace in the board plane (u, v) [m] over the mission's path, "
                     "and its distance from the path [mm] over time.",
                     ["push_and_slide"], drawing_figure, runs["push_and_slide"], drawing, experiments_dir)

    tables, skipped, table_error = demo_tables(results_dir, experiments_dir, results)
    if table_error:
        problem(table_error)
    not_found = [n for n in configured if n not in names]
    runtime = time.time() - started
    index = os.path.join(results_dir, "index.html")
    write_index(results_dir, index, tables, skipped, table_error, rows, figures, not_found, absent, errors, runtime)
    print("report.py: %d figure(s) in %s, %s (%.1f s)%s" % (
        sum(1 for f, _, _ in figures if f.startswith("figures/")), fig_dir, index, runtime,
        "; %d problem(s), see above" % len(errors) if errors else ""))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
