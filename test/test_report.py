#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""scripts/report.py on made-up results whose phases are known by construction, run as `make report` runs it (a
subprocess on a results directory and config/experiments).

- A rope_pull_3-like run, its CSV with the header the recorder writes (read from ExperimentRecorder::writeCsv in
  src/experiments/experiment_metrics.cpp, so the test follows the recorder), nan set points in the first rows, on
  the ground (a contact) until t = 1 s, a 10 N pull_fx from t = 2 to 4 s that ground truth also carries (so not a
  contact), and a 3 N touch from t = 5 to 5.6 s without a pull (a contact): exit 0, the pose, wrench and rope-pull
  figures are complete PNGs (signature, IHDR, CRCs, IDAT the size IHDR says) with the pull (gold) and contact
  (grey) shading in the pixels, and index.html embeds them by relative path, names the experiment with its status
  and carries demo_table.py's row for the pull. Without the results' `pulls:` block the table says so and the
  figures are still drawn.
- The phases report.py derives (Run.pulling, Run.contact, runs_of, pull_kinds, imported from scripts/report.py):
  the pull [2, 4] s and the contacts [0, 1] and [5, 5.6] s, each within one sample, the pull along +x_W.
- tof_servoing with <name>_normals.csv, without it and with an unreadable one: the vault figure is drawn each
  time; the index says whether the normals are in it, and an unreadable file is named (exit 1).
- Bad input: a results directory that does not exist and an empty one exit 2 naming it; a truncated CSV (the
  last row cut, as a killed run leaves it) beside a good run exits 1 naming that file, and the good run's figures
  are still written."""
import html
import importlib.util
import os
import re
import struct
import subprocess
import sys
import tempfile
import unittest
import zlib

import numpy as np
import yaml

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
SCRIPT = os.path.join(ROOT, "scripts", "report.py")
EXPERIMENTS = os.path.join(ROOT, "config", "experiments")
RECORDER = os.path.join(ROOT, "src", "experiments", "experiment_metrics.cpp")
DT = 0.004  # [s] the recorder's 250 Hz
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
# The shading's colours over the white axes background (report.py: gold at alpha 0.30, tab:grey at alpha 0.25):
# 255 (1 - a) + c a per channel.
PULL_RGB = (255, 243, 178)
CONTACT_RGB = (223, 223, 223)

# The rope pull's phases, as sample indices (t = k DT, k = 1..N) so that no boundary depends on rounding.
PULL_K = (500, 1000)        # t = 2.000 .. 4.000 s inclusive: pull_fx = 10 N
GROUND_K = (1, 249)         # t = 0.004 .. 0.996 s: on the ground (gt_fz = 20 N)
TOUCH_K = (1250, 1400)      # t = 5.000 .. 5.600 s: a touch (gt_fx = -3 N, no pull)
SP_FROM_K = 125             # the set point is nan before t = 0.5 s (nothing commanded)
PULL_N, LAW_M, OURS_M = 10.0, 0.0283, 0.0311


def recorder_header():
    """The CSV header ExperimentRecorder::writeCsv writes (its concatenated string literals)."""
    with open(RECORDER) as f:
        src = f.read()
    body = src[src.index("ExperimentRecorder::writeCsv"):]
    m = re.search(r'f << ((?:"[^"]*"\s*)+);', body)
    if not m:
        raise RuntimeError("%s: no header literal found in writeCsv" % RECORDER)
    header = "".join(re.findall(r'"([^"]*)"', m.group(1)))
    if not header.endswith("\\n"):
        raise RuntimeError("%s: writeCsv's header %r does not end the line" % (RECORDER, header))
    return header[:-2].split(",")


HEADER = recorder_header()


def write_csv(path, columns):
    missing = [c for c in HEADER if c not in columns]
    assert not missing, missing
    np.savetxt(path, np.stack([columns[c] for c in HEADER], 1), fmt="%.9g", delimiter=",", header=",".join(HEADER),
               comments="")


def write_yaml(path, data):
    with open(path, "w") as f:
        yaml.safe_dump(data, f, default_flow_style=None)


def quat_yaw(yaw):
    return np.cos(yaw / 2), 0.0 * yaw, 0.0 * yaw, np.sin(yaw / 2)


def rope_pull_columns(n=1750):
    """A 7 s take-off, pull and touch with the phases above."""
    k = np.arange(1, n + 1)
    t = k * DT
    z = np.where(t < 1.0, 0.25, np.minimum(1.0, 0.25 + 0.75 * (t - 1.0) / 0.8))
    x = np.where(k >= PULL_K[0], 0.03 * (1.0 - np.exp(-(t - 2.0) / 0.3)), 0.0)
    x = np.where(k > PULL_K[1], 0.03 * (1.0 - np.exp(-2.0 / 0.3)) * np.exp(-(t - 4.0) / 0.3), x)
    yaw = np.radians(2.0) * np.sin(2 * np.pi * 0.5 * t)
    qw, qx, qy, qz = quat_yaw(yaw)
    zero, one = 0.0 * t, 1.0 + 0.0 * t
    c = {"t": t, "x": x, "y": zero, "z": z, "qw": qw, "qx": qx, "qy": qy, "qz": qz,
         "x_ref": zero, "y_ref": zero, "z_ref": one, "qw_ref": one, "qx_ref": zero, "qy_ref": zero, "qz_ref": zero}
    pull = (k >= PULL_K[0]) & (k <= PULL_K[1])
    ground = (k >= GROUND_K[0]) & (k <= GROUND_K[1])
    touch = (k >= TOUCH_K[0]) & (k <= TOUCH_K[1])
    f = {"pull_fx": np.where(pull, PULL_N, 0.0)}
    f["gt_fx"] = f["pull_fx"] + np.where(touch, -3.0, 0.0)  # free flight: ground truth is the pull, and the touch
    f["gt_fz"] = np.where(ground, 20.0, 0.0)  # the ground carries the weight before the take-off
    me = {"fx": 0.3, "fy": -0.2, "fz": -2.5, "tx": 0.2, "ty": 0.0, "tz": 0.0}
    for a in ("fx", "fy", "fz", "tx", "ty", "tz"):
        for p in ("gt_", "pull_"):
            c[p + a] = f.get(p + a, zero)
        c["me_" + a] = me[a] + zero
        c["est_" + a] = c["gt_" + a] + c["me_" + a] + 0.05 * np.sin(2 * np.pi * 3.0 * t)
    commanded = k >= SP_FROM_K
    for a, v in (("x", zero), ("y", zero), ("z", z), ("qw", one), ("qx", zero), ("qy", zero), ("qz", zero)):
        c[a + "_sp"] = np.where(commanded, v, np.nan)
    return c


def rope_pull_results(with_pulls=True):
    r = {"experiment": "rope_pull_3", "preset": "rope_pull_3", "estimator": "paper", "missed_lockstep_steps": 0,
         "measure_from_s": 1.5, "estimate_rmse": [0.05, 0.05, 0.05, 0.005, 0.005, 0.005], "tares": []}
    if with_pulls:
        r["pulls"] = [{"force_n": [PULL_N, 0.0, 0.0], "yaw_torque_nm": 0.0, "peak_translation_m": 0.0301,
                       "end_hold_translation_m": OURS_M, "end_hold_along_pull_m": OURS_M,
                       "law_end_hold_along_pull_m": LAW_M, "peak_yaw_rad": 0.03, "end_hold_yaw_rad": 0.01,
                       "law_end_hold_yaw_rad": 0.01}]
    return r


def write_rope_pull(directory, with_pulls=True):
    write_csv(os.path.join(directory, "rope_pull_3.csv"), rope_pull_columns())
    write_yaml(os.path.join(directory, "rope_pull_3.yaml"), rope_pull_results(with_pulls))
    with open(os.path.join(directory, "rope_pull_3.status"), "w") as f:
        f.write("ok %s\n" % os.path.join(directory, "rope_pull_3.yaml"))


def write_tof_servoing(directory, normals):
    """A 12 s flight under the vault (tof_servoing.yaml's cylinder: lowest at z = 4 m), pitched -150 deg, in
    contact from 5 to 9 s; normals: None, "good" or "bad" (its header lacks error_deg)."""
    n = 3000
    t = np.arange(1, n + 1) * DT
    s = np.clip((t - 5.0) / 4.0, 0.0, 1.0)  # the slide
    x = 0.3 * s
    z = np.where(t < 3.0, 2.5 + 0.5 * t / 3.0, 3.0 + 0.5 * np.clip((t - 3.0) / 2.0, 0.0, 1.0))
    pitch = np.radians(-150.0) * np.clip(t / 3.0, 0.0, 1.0)
    zero, one = 0.0 * t, 1.0 + 0.0 * t
    qw, qy = np.cos(pitch / 2), np.sin(pitch / 2)
    c = {"t": t, "x": x, "y": zero, "z": z, "qw": qw, "qx": zero, "qy": qy, "qz": zero,
         "x_ref": zero, "y_ref": zero, "z_ref": 2.5 + zero, "qw_ref": one, "qx_ref": zero, "qy_ref": zero,
         "qz_ref": zero, "x_sp": x, "y_sp": zero, "z_sp": z + 0.1, "qw_sp": qw, "qx_sp": zero, "qy_sp": qy,
         "qz_sp": zero}
    contact = (t >= 5.0) & (t <= 9.0)
    for a in ("fx", "fy", "fz", "tx", "ty", "tz"):
        c["gt_" + a] = np.where(contact, -3.6 if a == "fz" else 0.0, 0.0)
        c["me_" + a], c["pull_" + a] = zero, zero
        c["est_" + a] = c["gt_" + a] + 0.02 * np.sin(2 * np.pi * t)
    write_csv(os.path.join(directory, "tof_servoing.csv"), c)
    write_yaml(os.path.join(directory, "tof_servoing.yaml"), {
        "experiment": "tof_servoing", "preset": "tof_servoing", "estimator": "paper", "missed_lockstep_steps": 0,
        "measure_from_s": 0, "estimate_rmse": [0.1, 0.1, 0.1, 0.01, 0.01, 0.01], "pulls": [],
        "mission": {"final_step": "retreat", "done": 0,
                    "steps": [{"t_s": 1.0, "step": "approach"}, {"t_s": 4.0, "step": "contact"},
                              {"t_s": 5.0, "step": "slide"}, {"t_s": 9.0, "step": "retreat"}]},
        "servoing": {"slid": 0}})
    with open(os.path.join(directory, "tof_servoing.status"), "w") as f:
        f.write("ok %s\n" % os.path.join(directory, "tof_servoing.yaml"))
    if normals:
        m = 20
        tn = 5.0 + 0.2 * np.arange(m)
        px = np.linspace(0.0, 0.3, m)
        pz = 7.0 - np.sqrt(9.0 - px ** 2)
        true_n = np.stack([px / 3.0, 0.0 * px, (pz - 7.0) / 3.0], 1)  # the cylinder's normal, out of it
        err = np.radians(0.5)
        est_n = np.stack([true_n[:, 0] * np.cos(err) + true_n[:, 2] * np.sin(err), 0.0 * px,
                          -true_n[:, 0] * np.sin(err) + true_n[:, 2] * np.cos(err)], 1)
        cols = [tn, px, 0.0 * px, pz, est_n[:, 0], est_n[:, 1], est_n[:, 2], true_n[:, 0], true_n[:, 1],
                true_n[:, 2], 0.5 + 0.0 * px]
        header = "t,px,py,pz,nx,ny,nz,true_nx,true_ny,true_nz,error_deg"
        if normals == "bad":
            cols, header = cols[:-1], header.rsplit(",", 1)[0]
        np.savetxt(os.path.join(directory, "tof_servoing_normals.csv"), np.stack(cols, 1), fmt="%.9g",
                   delimiter=",", header=header, comments="")


def png_info(path):
    """(width, height) of a complete PNG: the signature, IHDR first, every chunk's CRC, IEND last and the inflated
    IDAT exactly as long as IHDR's size and colour type say (a truncated or unfinished file fails)."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != PNG_SIGNATURE:
        raise AssertionError("%s: not a PNG (signature %r)" % (path, data[:8]))
    pos, chunks, idat = 8, [], b""
    while pos < len(data):
        if pos + 12 > len(data):
            raise AssertionError("%s: a truncated chunk at byte %d" % (path, pos))
        length, ctype = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])
        if len(body) != length or zlib.crc32(ctype + body) != crc:
            raise AssertionError("%s: chunk %r at byte %d truncated or its CRC wrong" % (path, ctype, pos))
        chunks.append(ctype)
        if ctype == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
        elif ctype == b"IDAT":
            idat += body
        pos += 12 + length
    if not chunks or chunks[0] != b"IHDR" or chunks[-1] != b"IEND" or b"IDAT" not in chunks:
        raise AssertionError("%s: chunks %s (IHDR first, IDAT, IEND last expected)" % (path, chunks))
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[colour]
    row = 1 + (width * channels * depth + 7) // 8  # a filter byte, then the pixels
    raw = zlib.decompress(idat)
    if len(raw) != height * row:
        raise AssertionError("%s: %d bytes of pixel data, %d x %d needs %d" % (path, len(raw), width, height,
                                                                              height * row))
    return width, height


def colour_pixels(path, rgb, tol=3):
    """How many pixels of the PNG are within tol of rgb (0..255) in every channel."""
    import matplotlib.image
    img = matplotlib.image.imread(path)  # floats 0..1, RGB(A)
    px = np.round(img[..., :3] * 255.0)
    return int(np.count_nonzero(np.all(np.abs(px - np.asarray(rgb, float)) <= tol, axis=-1)))


def load_report():
    spec = importlib.util.spec_from_file_location("report", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def run_report(results_dir):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, SCRIPT, results_dir, EXPERIMENTS], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, universal_newlines=True, env=env, timeout=120)


def read(path):
    with open(path) as f:
        return f.read()


class Report(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="omav_report_")
        self.dir = self._tmp.name

    def tearDown(self):
        self._tmp.cleanup()

    def assert_figure(self, rel, min_size=(600, 400)):
        path = os.path.join(self.dir, rel)
        self.assertTrue(os.path.isfile(path), "%s not written" % rel)
        w, h = png_info(path)
        self.assertGreaterEqual(w, min_size[0], rel)
        self.assertGreaterEqual(h, min_size[1], rel)
        self.assertLessEqual(max(w, h), 5000, rel)
        return path

    def test_rope_pull(self):
        write_rope_pull(self.dir)
        out = run_report(self.dir)
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        for fig in ("pose", "wrench"):
            path = self.assert_figure("figures/rope_pull_3_%s.png" % fig)
            self.assertGreater(png_info(path)[0], png_info(path)[1], "a 3 x 2 grid is landscape")
            # the shading is in the picture: the pull (gold) and the contacts (grey)
            self.assertGreater(colour_pixels(path, PULL_RGB), 5000, "%s: no pull shading" % fig)
            self.assertGreater(colour_pixels(path, CONTACT_RGB), 2000, "%s: no contact shading" % fig)
        self.assert_figure("figures/rope_pulls.png", (300, 300))
        page = read(os.path.join(self.dir, "index.html"))
        for rel in ("figures/rope_pull_3_pose.png", "figures/rope_pull_3_wrench.png", "figures/rope_pulls.png"):
            self.assertIn('<img src="%s"' % rel, page)
        self.assertIn('<h3 id="rope_pull_3">rope_pull_3</h3>', page)
        status = "ok %s" % os.path.join(self.dir, "rope_pull_3.yaml")
        self.assertIn('<td class="ok">%s</td>' % html.escape(status), page)
        self.assertNotIn("Problems", page)
        # demo_table.py's rope row for this pull: the kind, the law's and our end of hold
        table = re.search(r"<pre>(.*?)</pre>", page, re.S)
        self.assertIsNotNone(table, "no table in index.html")
        row = next((l for l in table.group(1).splitlines() if l.startswith("rope_pull_3 ")), "")
        for cell in ("%.0f N" % PULL_N, "%.3f m" % LAW_M, "%.3f (peak" % OURS_M):
            self.assertIn(cell, row, table.group(1))
        # the experiments of config/experiments not in the results are listed
        self.assertIn("rope_pull_1", page[page.index("Not found in this results directory"):])

    def test_missing_pulls_block(self):
        write_rope_pull(self.dir, with_pulls=False)
        out = run_report(self.dir)
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        self.assert_figure("figures/rope_pull_3_pose.png")
        self.assert_figure("figures/rope_pull_3_wrench.png")
        self.assertIn("--rope rope_pull_3: no `pulls:` in the results", read(os.path.join(self.dir, "index.html")))

    def test_phases_from_the_data(self):
        report = load_report()
        write_rope_pull(self.dir)
        d = report.load_csv(os.path.join(self.dir, "rope_pull_3.csv"), report.COLUMNS)
        with open(os.path.join(EXPERIMENTS, "rope_pull_3.yaml")) as f:
            experiment = yaml.safe_load(f)
        run = report.Run("rope_pull_3", d, rope_pull_results(), experiment)
        self.assertIsNotNone(run.p_sp, "the set point columns were not read")
        self.assertTrue(np.isnan(run.p_sp[0]).all())  # nan where nothing was commanded
        t = run.t
        pulls = report.runs_of(run.pulling, t)
        self.assertEqual(len(pulls), 1, [(t[a], t[b - 1]) for a, b in pulls])
        a, b = pulls[0]
        self.assertAlmostEqual(t[a], 2.0, delta=DT * 1.001)
        self.assertAlmostEqual(t[b - 1], 4.0, delta=DT * 1.001)
        # the pull is in ground truth too (free flight): not a contact; the ground and the touch are
        contacts = [(t[a], t[b - 1]) for a, b in report.runs_of(run.contact, t)]
        self.assertEqual(len(contacts), 2, contacts)
        for (start, end), (k0, k1) in zip(contacts, (GROUND_K, TOUCH_K)):
            self.assertAlmostEqual(start, k0 * DT, delta=DT * 1.001)
            self.assertAlmostEqual(end, k1 * DT, delta=DT * 1.001)
        self.assertFalse(run.contact[run.pulling].any())
        kinds = report.pull_kinds(run)
        self.assertEqual(len(kinds), 1)
        self.assertEqual(kinds[0][2], "force")
        self.assertGreater(kinds[0][3][0], 0.99, "the pull is along +x_W")

    def test_vault_with_and_without_normals(self):
        drawn = {}
        for normals in ("good", None, "bad"):
            with self.subTest(normals=normals), tempfile.TemporaryDirectory(prefix="omav_report_vault_") as d:
                self.dir = d
                write_tof_servoing(d, normals)
                out = run_report(d)
                path = self.assert_figure("figures/tof_servoing_vault.png")
                with open(path, "rb") as f:
                    drawn[normals] = f.read()
                page = read(os.path.join(d, "index.html"))
                self.assertIn('<img src="figures/tof_servoing_vault.png"', page)
                if normals == "good":
                    self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
                    self.assertIn("the ToF normal estimates (coloured by their error)", page)
                    self.assertNotIn("tof_servoing_normals.csv", page)
                elif normals is None:
                    self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
                    self.assertIn("normals not drawn: no tof_servoing_normals.csv in the results", page)
                    self.assertIn("tof_servoing_normals.csv (the vault figure is drawn without", page)
                else:
                    self.assertEqual(out.returncode, 1, out.stdout + out.stderr)
                    self.assertIn(os.path.join(d, "tof_servoing_normals.csv"), out.stderr)
                    self.assertIn("error_deg", out.stderr)
                    self.assertIn("normals not drawn: tof_servoing_normals.csv unreadable", page)
        self.dir = self._tmp.name
        self.assertNotEqual(drawn["good"], drawn[None], "the normals changed nothing in the vault figure")

    def test_results_directory_missing(self):
        missing = os.path.join(self.dir, "no_such_results")
        out = run_report(missing)
        self.assertEqual(out.returncode, 2, out.stdout + out.stderr)
        self.assertIn(missing, out.stderr)
        self.assertFalse(os.path.exists(missing))  # not created

    def test_results_directory_empty(self):
        out = run_report(self.dir)
        self.assertEqual(out.returncode, 2, out.stdout + out.stderr)
        self.assertIn(self.dir, out.stderr)

    def test_truncated_csv_beside_a_good_run(self):
        write_rope_pull(self.dir)
        # estimator_step (an experiment of config/experiments, in no table): its last row cut in the middle
        bad = os.path.join(self.dir, "estimator_step.csv")
        write_csv(bad, rope_pull_columns(400))
        with open(bad) as f:
            text = f.read()
        last = text.rstrip("\n").rsplit("\n", 1)[1]
        with open(bad, "w") as f:
            f.write(text[:len(text) - len(last) - 1] + ",".join(last.split(",")[:20]) + "\n")
        with open(os.path.join(self.dir, "estimator_step.status"), "w") as f:
            f.write("ok %s\n" % os.path.join(self.dir, "estimator_step.yaml"))
        out = run_report(self.dir)
        self.assertEqual(out.returncode, 1, out.stdout + out.stderr)
        self.assertIn(bad, out.stderr)
        self.assert_figure("figures/rope_pull_3_pose.png")
        self.assert_figure("figures/rope_pull_3_wrench.png")
        self.assertFalse(os.path.exists(os.path.join(self.dir, "figures", "estimator_step_pose.png")))
        page = read(os.path.join(self.dir, "index.html"))
        self.assertIn('<h2 class="bad">Problems</h2>', page)
        self.assertIn(html.escape(bad), page)
        self.assertIn('<img src="figures/rope_pull_3_pose.png"', page)

    def test_a_run_gone_bad_leaves_no_old_figure(self):
        write_rope_pull(self.dir)
        self.assertEqual(run_report(self.dir).returncode, 0)
        self.assert_figure("figures/rope_pull_3_pose.png")
        path = os.path.join(self.dir, "rope_pull_3.csv")
        with open(path) as f:
            text = f.read()
        with open(path, "w") as f:
            f.write(text[:len(text) // 2].rsplit("\n", 1)[0] + "\n1.0,2.0\n")  # a killed run's tail
        out = run_report(self.dir)
        self.assertEqual(out.returncode, 1, out.stdout + out.stderr)
        for name in ("rope_pull_3_pose.png", "rope_pull_3_wrench.png", "rope_pulls.png"):
            self.assertFalse(os.path.exists(os.path.join(self.dir, "figures", name)), name + " left from before")


if __name__ == "__main__":
    unittest.main()
