#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""Prints the tables of `make demo`.

Rope pulls (realistic runs: a rope from a world point, a hand's tremor, the plant's lags and model errors): the
paper's statement, the law's prediction and ours. Law checks (clean body-fixed pulls): every axis of every pull
against the independent law K~^-1 M~^-1 tau_e, with its deviation.

Contact experiments (the surface planner's missions): the paper's figure beside ours, from the results'
`contact:` block (ground truth over the path step) or, on a curved surface, `servoing:` (over the slide step).
NDT missions (`ndt:`): the rows, then the table of the points and the path of the potential map made onboard.

Force evaluation (`force_eval:`, scripts/force_eval.py): the RMSE of the force estimate against the wall's
filtered sensor per axis beside the paper's Table IV, for each estimator configuration, the hover noise and the
onboard pose RMSE; `--compare a:b` puts the rope pulls of two configurations side by side.

Rotor out (`rotor_failure:`, issue 16): the peak displacement after the failure beside the bound the file derives
(its `lt` checks) and the same run's motion before it; the estimate's error and how long it was "large".

Usage: demo_table.py <results_dir> <experiments_dir> --rope name [...] --law name [...] [--contact name [...]]
                     [--force name [...]] [--compare name:name [...]] [--rotor-out name [...]]
"""
import sys

import yaml

AXES = ("x", "y", "z", "roll", "pitch", "yaw")


def table(lines):
    widths = [max(len(str(l[i])) for l in lines) for i in range(len(lines[0]))]
    for k, l in enumerate(lines):
        print("  ".join(str(c).ljust(w) for c, w in zip(l, widths)).rstrip())
        if k == 0:
            print("  ".join("-" * w for w in widths))


def rope_rows(name, experiment, result):
    rows = []
    seen = set()
    for p in result["pulls"]:
        if p["yaw_torque_nm"]:
            kind = "%.0f N m yaw" % p["yaw_torque_nm"]
            law = "yaw %.3f rad" % p["law_end_hold_yaw_rad"]
            ours = "yaw %.3f (peak %.3f) rad, transl. peak %.3f m" % (
                p["end_hold_yaw_rad"], p["peak_yaw_rad"], p["peak_translation_m"])
        else:
            f = max(abs(v) for v in p["force_n"])
            kind = "%.0f N" % f
            law = "%.3f m" % p["law_end_hold_along_pull_m"]
            ours = "%.3f (peak %.3f) m" % (p["end_hold_along_pull_m"], p["peak_translation_m"])
        if kind in seen:  # repeated pulls of one kind: the first is shown
            continue
        seen.add(kind)
        rows.append((name if not rows else "", experiment.get("paper", "") if not rows else "", kind, law, ours))
    return rows


def worst_deviation(experiment, result):
    """Largest |ours - law| / (rel_tol |law| + abs_tol) over the file's displacement checks: <= 1 passes."""
    worst = 0.0
    for c in experiment.get("checks", []):
        q = c.get("quantity")
        if not isinstance(q, str) or not q.startswith("pulls[*].end_hold_displacement["):
            continue
        axis = int(q.split("[")[-1].rstrip("]"))
        for p in result["pulls"]:
            ours, law = p["end_hold_displacement"][axis], p["law_end_hold_displacement"][axis]
            bound = c.get("rel_tol", 0.0) * abs(law) + c.get("abs_tol", 0.0)
            worst = max(worst, abs(ours - law) / bound)
    return worst


def law_rows(name, result):
    rows = []
    for i, p in enumerate(result["pulls"]):
        law, ours = p["law_end_hold_displacement"], p["end_hold_displacement"]
        cells = []
        for a in range(6):
            unit = "m" if a < 3 else "rad"
            cells.append("%s %+.3f/%+.3f %s" % (AXES[a], ours[a], law[a], unit))
        force = "[" + ", ".join("%.1f" % v for v in p["force_n"]) + "] N"
        rows.append((name if i == 0 else "", force, "  ".join(cells[:3]), "  ".join(cells[3:])))
    return rows


def servoing_rows(name, result):
    s = result["servoing"]
    if not s.get("slid"):
        return [(name, "mission: %s" % result.get("mission", {}).get("final_step", "?"), "no line", "", "")]
    return [
        (name, "0.53 m traced in contact (paper)", "%.3f m in %.2f s" % (s["traced_m"], s["contact_time_s"]), "", ""),
        ("", "at about 0.17 m/s on average (paper)", "%.3f m/s" % s["mean_speed_m_s"], "", ""),
        ("", "contact kept >= 98 % of the line", "%.1f %%" % (100.0 * s["kept_fraction"]), "", ""),
        ("", "z_t to the true normal <= 3 deg (static contact)",
         "%.2f deg before the line; along it mean %.2f, worst %.2f deg" % (
             s["worst_angle_before_line_deg"], s["mean_normal_angle_deg"], s["worst_normal_angle_deg"]), "", ""),
        ("", "translation only rotates about y_t (paper)", "about x_t at most %.2f deg" % s["worst_tilt_about_x_t_deg"],
         "", ""),
        ("", "ToF normal estimate against the true normal (report)",
         "mean %.2f deg, worst %.2f deg over %d estimates (contact to retreat)" % (
             s["normal_error_mean_deg"], s["normal_error_worst_deg"], s["normal_estimates"]), "", ""),
        ("", "one contact; onboard drift 'several cm' (paper)",
         "%d ground-truth contact(s), contact_state %d in / %d out; drift %.3f m at the first contact, push %.2f N"
         % (s["episodes"], s["state_entries"], s["state_exits"], s["drift_at_contact_m"], s["mean_normal_force_n"]),
         "", ""),
    ]


def ndt_rows(name, result):
    n = result["ndt"]
    return [
        (name, "9/9 points measured, 5 cm apart (paper)", "%d/%d (%d readings recorded)"
         % (n["measured"], n["points"], n["readings"]), "", ""),
        ("", "force at each point near the law's %.2f N (paper: about 1.8 N)" % n["table"][0]["law_force_n"],
         "mean %.2f N, worst %.1f %% off" % (n["mean_true_force_n"], 100.0 * n["worst_force_rel_error"]), "", ""),
        ("", "point position along the face <= 1 cm", "worst %.4f m" % n["worst_along_face_error_m"], "", ""),
        ("", "corrosion at points 2 and 3 (paper), ASTM C876", "%d corroded found (%d in the field), %d misclassified"
         % (n["corroded_measured"], n["corroded_expected"], n["misclassified"]), "", ""),
        ("", "no reading taken out of contact", "%d" % n["readings_without_contact"], "", ""),
    ]


def ndt_table(name, result):
    n = result["ndt"]
    print("%s: the inspection (ground truth position and force at each reading; potential map %s)"
          % (name, n["map_png"]))
    lines = [("point", "y [m]", "force [N] (est.)", "potential [mV CSE]", "resistance [kOhm]", "class (field)")]
    for r in n["table"]:
        if not r["measured"]:
            lines.append((r["number"], "%.3f" % r["planned_m"][1], "not measured", "", "", r["expected_class"]))
            continue
        lines.append((r["number"], "%.3f" % r["position_m"][1], "%.2f (%.2f)" % (r["force_n"], r["estimated_force_n"]),
                      "%.0f" % r["potential_mv"], "%.1f" % r["resistance_kohm"],
                      "%s (%s)" % (r["class"], r["expected_class"])))
    table(lines)
    print()


def contact_rows(name, result):
    if "servoing" in result:
        return servoing_rows(name, result)
    if "ndt" in result:
        return ndt_rows(name, result)
    c = result.get("contact", {})
    if not c.get("drawn"):
        return [(name, "mission: %s" % result.get("mission", {}).get("final_step", "?"), "no drawing", "", "")]
    att = c["worst_attitude_axis_rad"]
    return [
        (name, "attitude error <= 0.07 rad in contact",
         "roll %.3f pitch %.3f yaw %.3f rad (norm %.3f)" % (att[0], att[1], att[2], c["worst_attitude_rad"]), "", ""),
        ("", "contact kept >= 98 % of the drawing", "%.1f %%" % (100.0 * c["kept_fraction"]), "", ""),
        ("", "push m*_z K~_z d = %.2f N (+-15 %%)" % c["law_force_n"],
         "%.3f N (%+.1f %%)" % (c["mean_normal_force_n"],
                                100.0 * (c["mean_normal_force_n"] / c["law_force_n"] - 1.0)), "", ""),
        ("", "drawing error <= 2 cm RMS",
         "%.4f m RMS (worst %.4f m)" % (c["drawing_rms_m"], c["drawing_max_m"]), "", ""),
        ("", "one contact, no bouncing",
         "%d ground-truth contact(s), contact_state %d in / %d out, touch peak %.1f N"
         % (c["episodes"], c["state_entries"], c["state_exits"], c["max_normal_force_n"]), "", ""),
    ]


def force_rows(name, result):
    e = result["force_eval"]
    gains = "paper (K_I 1)" if result.get("estimator") == "paper" else result.get("estimator", "?")
    return [(name, gains, "%.2f %.2f %.2f" % tuple(e["rmse_n"]), "%.2f %.2f %.2f" % tuple(e["untared_rmse_n"]),
             "%.2f %.2f %.2f" % tuple(e["paper_rmse_n"]), "%.3f %.3f %.3f" % tuple(e["hover_std_n"]),
             "%.1f" % e["hold_sensor_n"][0])]


def pose_rows(name, result):
    e = result["force_eval"]
    return [(name, "%.1f %.1f %.1f" % tuple(1e3 * v for v in e["pose_rmse_m"]),
             "%.3f %.3f %.3f" % tuple(e["pose_rmse_rad"]),
             "%.1f %.1f %.1f / %.3f %.3f %.3f" % (*(1e3 * v for v in e["paper_pose_rmse"][:3]),
                                                 *e["paper_pose_rmse"][3:]))]


def compare_rows(first, second, load):
    rows = []
    results = [load(first)[1], load(second)[1]]
    for i, p in enumerate(results[0]["pulls"]):
        q = results[1]["pulls"][i]
        if p["yaw_torque_nm"]:
            kind, unit = "%.0f N m yaw" % p["yaw_torque_nm"], "rad"
            a, b = (p["peak_yaw_rad"], p["end_hold_yaw_rad"]), (q["peak_yaw_rad"], q["end_hold_yaw_rad"])
        else:
            kind, unit = "%.0f N" % max(abs(v) for v in p["force_n"]), "m"
            a, b = (p["peak_translation_m"], p["end_hold_along_pull_m"]), (q["peak_translation_m"],
                                                                         q["end_hold_along_pull_m"])
        rows.append(("%s / %s" % (first, second) if not rows else "", "%d: %s" % (i, kind),
                     "%.3f / %.3f %s" % (a[0], b[0], unit), "%.3f / %.3f %s" % (a[1], b[1], unit)))
    return rows


def bound(experiment, quantity):
    for c in experiment.get("checks", []):
        if c.get("quantity") == quantity and "lt" in c:
            return c["lt"]
    return float("nan")


def rotor_out_rows(name, experiment, result):
    f = result["rotor_failure"]
    return [(name, "%d at %.2f s, told %.0f ms later" % (f["rotor"], f["at_s"], 1e3 * (f["declared_at_s"] - f["at_s"])),
             "%.3f m (bound %.3f, before %.3f)" % (f["peak_translation_m"],
                                                  bound(experiment, "rotor_failure.peak_translation_m"),
                                                  f["before_peak_translation_m"]),
             "%.3f rad (bound %.3f, before %.3f)" % (f["peak_attitude_rad"],
                                                    bound(experiment, "rotor_failure.peak_attitude_rad"),
                                                    f["before_peak_attitude_rad"]),
             "%.2f N (before %.2f), %.3f s > %.1f N" % (f["peak_estimate_error_n"], f["before_peak_estimate_error_n"],
                                                       f["estimate_error_above_s"], f["large_force_n"]),
             "%.2f N" % f["model_error_change_n"])]


def main():
    args = sys.argv[1:]
    results_dir, experiments_dir = args[0], args[1]

    def names(flag):
        if flag not in args:
            return []
        rest = args[args.index(flag) + 1:]
        return [a for a in rest[:next((i for i, a in enumerate(rest) if a.startswith("--")), len(rest))]]

    rope, law, contact = names("--rope"), names("--law"), names("--contact")
    force, compare, rotor_out = names("--force"), names("--compare"), names("--rotor-out")

    def load(name):
        return (yaml.safe_load(open("%s/%s.yaml" % (experiments_dir, name))),
                yaml.safe_load(open("%s/%s.yaml" % (results_dir, name))))

    notes = []
    if rope:
        print("Rope pulls (Section VI-B), realistic: rope from a world point, tremor, plant lags and model errors")
        lines = [("experiment", "paper", "pull", "law (end of hold)", "ours (end of hold, peak)")]
        for name in rope:
            experiment, result = load(name)
            lines += rope_rows(name, experiment, result)
            notes.append((name, result))
        table(lines)
        print()
    if law:
        print("Law checks: every axis, ours/law at the end of the hold (law = K~^-1 M~^-1 (pull + model error))")
        lines = [("experiment", "pull at the tip", "translation ours/law", "rotation ours/law")]
        summary = []
        for name in law:
            experiment, result = load(name)
            lines += law_rows(name, result)
            summary.append("%s: worst axis at %.0f %% of its tolerance (15 %% of the law + noise floor)"
                           % (name, 100.0 * worst_deviation(experiment, result)))
            notes.append((name, result))
        table(lines)
        for s in summary:
            print(s)
        print()
    if contact:
        print("Contact (Sections VI-C, VI-D, VI-E): the surface planner's missions, ground truth over the drawing or line")
        lines = [("experiment", "paper / issue", "ours", "", "")]
        for name in contact:
            experiment, result = load(name)
            lines += contact_rows(name, result)
            notes.append((name, result))
        table([l[:3] for l in lines])
        print()
        for name in contact:
            result = load(name)[1]
            if "ndt" in result:
                ndt_table(name, result)
    if force:
        print("Force evaluation (Section VI-F, Table IV): the estimate (onboard estimation) against the wall's sensor, "
              "Butterworth 5th order 5 Hz zero-phase; RMSE over the mission [N]")
        lines = [("experiment", "estimator", "RMSE fx fy fz (tared)", "untared", "paper", "hover std fx fy fz",
                  "hold push")]
        for name in force:
            experiment, result = load(name)
            lines += force_rows(name, result)
            notes.append((name, result))
        table(lines)
        print("(tared: the estimate minus the planner's tare in hover, as the controller uses it; untared: the raw "
              "estimate, its offset the plant's model error)")
        print()
        print("Onboard pose RMSE against ground truth over the same windows (a check of the plant's noise model)")
        lines = [("experiment", "x y z [mm]", "roll pitch yaw [rad]", "paper Table IV")]
        for name in force:
            lines += pose_rows(name, load(name)[1])
        table(lines)
        print()
    if compare:
        print("Rope pulls with the paper's estimator / the fast one: peak and end of hold")
        lines = [("experiments", "pull", "peak", "end of hold")]
        for pair in compare:
            first, second = pair.split(":")
            lines += compare_rows(first, second, load)
            notes.append((second, load(second)[1]))
        table(lines)
        print()
    if rotor_out:
        print("Rotor out (issue 16): eleven rotors; ground truth over the window after the failure, from the pose at it")
        lines = [("experiment", "rotor", "peak translation", "peak attitude", "estimate error", "survivor's model error")]
        for name in rotor_out:
            experiment, result = load(name)
            lines += rotor_out_rows(name, experiment, result)
            notes.append((name, result))
        table(lines)
        print()
    for name, result in notes:
        rmse = result["estimate_rmse"]
        print("%s: %d missed lockstep steps, estimate RMSE (from t = %.1f s, vs truth + model error) "
              "f %.2f %.2f %.2f N, tau %.3f %.3f %.3f N m"
              % (name, result["missed_lockstep_steps"], result.get("measure_from_s", 0.0), *rmse))


if __name__ == "__main__":
    main()
