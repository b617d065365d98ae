#!/usr/bin/python3
# SPDX-License-Identifier: BSD-3-Clause
"""Writes the checked-in seed corpus of the fuzz targets (test/fuzz/corpus/<target>/), deterministically:

    scripts/make_fuzz_seeds.py [test/fuzz/corpus]

- fuzz_allocator, fuzz_controller, fuzz_estimator, fuzz_conversions: byte strings from a fixed seed (the targets
  read any bytes as mostly physical values; see test/fuzz/fuzz_input.h), plus one of all zero bytes.
- fuzz_surface: 32 x 24 organised clouds as the target reads them (a shape byte, then float32 x, y, z per
  pixel): planes through the camera's rays at 0.3-3 m, tilted up to 60 deg, some with holes (NaN) and a step.
- fuzz_yaml: none here; scripts/fuzz.sh gives it config/, config/scenes/ and config/experiments/ as seeds.
"""
import math
import os
import random
import struct
import sys

WIDTH, HEIGHT, FOV_X, FOV_Y = 32, 24, 62.0, 45.0  # test/fuzz/fuzz_surface.cpp's camera


def plane_cloud(distance, tilt_deg, azimuth_deg, holes, step, rng):
    fx = (WIDTH / 2) / math.tan(math.radians(FOV_X / 2))
    fy = (HEIGHT / 2) / math.tan(math.radians(FOV_Y / 2))
    t, a = math.radians(tilt_deg), math.radians(azimuth_deg)
    n = (math.sin(t) * math.cos(a), math.sin(t) * math.sin(a), -math.cos(t))  # toward the camera
    out = bytearray([0])
    for v in range(HEIGHT):
        for u in range(WIDTH):
            ray = ((u + 0.5 - WIDTH / 2) / fx, (v + 0.5 - HEIGHT / 2) / fy, 1.0)
            d = distance + (0.05 if step and u > WIDTH // 2 else 0.0)
            denom = -(n[0] * ray[0] + n[1] * ray[1] + n[2] * ray[2])
            if denom <= 1e-3 or rng.random() < holes:
                out += struct.pack("<fff", math.nan, math.nan, math.nan)
                continue
            s = d / denom * (1.0 + rng.gauss(0.0, 0.003))
            out += struct.pack("<fff", ray[0] * s, ray[1] * s, ray[2] * s)
    return bytes(out)


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "test", "fuzz", "corpus")
    rng = random.Random(20261214)
    for target, sizes in (("fuzz_allocator", (64, 512, 2048)), ("fuzz_controller", (128, 1024, 4096)),
                          ("fuzz_estimator", (256, 2048, 4096)), ("fuzz_conversions", (64, 512, 4096))):
        d = os.path.join(root, target)
        os.makedirs(d, exist_ok=True)
        with open(os.path.join(d, "zeros"), "wb") as f:
            f.write(bytes(256))
        for i, n in enumerate(sizes):
            with open(os.path.join(d, "random_%d" % i), "wb") as f:
                f.write(bytes(rng.randrange(256) for _ in range(n)))
    d = os.path.join(root, "fuzz_surface")
    os.makedirs(d, exist_ok=True)
    for i, (dist, tilt, az, holes, step) in enumerate([(0.45, 0, 0, 0.0, False), (0.5, 30, 0, 0.1, False),
                                                       (1.0, 45, 90, 0.0, False), (2.0, 10, 200, 0.3, False),
                                                       (0.8, 0, 0, 0.0, True), (3.0, 60, 45, 0.05, False),
                                                       (0.3, 5, 300, 0.0, False)]):
        with open(os.path.join(d, "plane_%d" % i), "wb") as f:
            f.write(plane_cloud(dist, tilt, az, holes, step, rng))


if __name__ == "__main__":
    main()
