#!/usr/bin/python3
"""Writes scenes/terrain/valley.png: a 16-bit grayscale heightmap of a winding valley.

    tools/make-valley.py scenes/terrain/valley.png

The map is 24 x 12 km (scene size_m) at 385 x 193 samples. A valley floor at 0-100 m winds
east-west along y_c(x) = 6000 + 1500 sin(2 pi x / 12000) m, flat for 600 m either side of its
centre line and rising over the next 800 m to walls 1400 m high, above the scene's 600 m
flight altitude. Grey 0..65535 maps to the scene's height_min_m..height_max_m (0..1400).
Deterministic (fixed seed): re-running it reproduces the committed file byte for byte.
"""
import sys

import numpy as np

from heightmap_png import write_png16  # tools/heightmap_png.py, beside this script

SIZE_X, SIZE_Y, H_MAX = 24000.0, 12000.0, 1400.0
NX, NY = 385, 193
FLOOR_HALF, WALL_RISE = 600.0, 800.0


def centre_y(x):
    return 6000.0 + 1500.0 * np.sin(2 * np.pi * x / 12000.0)


def main():
    if len(sys.argv) != 2:
        print("usage: make-valley.py OUT.png", file=sys.stderr)
        return 2
    rng = np.random.default_rng(20261214)
    xs = np.linspace(0, SIZE_X, NX)
    ys = np.linspace(SIZE_Y, 0, NY)  # row 0 = north edge
    y, x = np.meshgrid(ys, xs, indexing="ij")
    # distance across the valley, measured normal to the winding centre line
    slope = 1500.0 * 2 * np.pi / 12000.0 * np.cos(2 * np.pi * x / 12000.0)
    across = np.abs(y - centre_y(x)) / np.sqrt(1 + slope ** 2)
    u = np.clip((across - FLOOR_HALF) / WALL_RISE, 0, 1)
    wall = H_MAX * (3 * u ** 2 - 2 * u ** 3)  # smoothstep from floor to crest
    floor = 100.0 * (0.5 + 0.5 * np.sin(x / 1700.0 + 0.7)) * (1 - u)  # a gently rolling floor
    h = np.clip(wall + floor + rng.uniform(-5, 5, size=x.shape), 0, H_MAX)
    write_png16(sys.argv[1], np.round(h / H_MAX * 65535).astype(np.uint16))
    return 0


if __name__ == "__main__":
    sys.exit(main())
