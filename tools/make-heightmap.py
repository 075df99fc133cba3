#!/usr/bin/python3
"""Writes the shipped terrain: a 16-bit grayscale PNG heightmap with a north-south ridge.

    tools/make-heightmap.py scenes/terrain/ridge.png

Deterministic (fixed seed): re-running it reproduces the committed file byte for byte.
The ridge crosses the map at x ~ 55 % of its width, with a saddle, spurs and fractal hills.
Grey 0..65535 maps to the scene's height_min_m..height_max_m.
"""
import sys

import numpy as np

from heightmap_png import write_png16  # tools/heightmap_png.py, beside this script


def fractal(n, rng, octaves=6):
    out = np.zeros((n, n))
    amp = 1.0
    for o in range(octaves):
        k = 2 ** (o + 2)
        coarse = rng.standard_normal((k + 1, k + 1))
        xs = np.linspace(0, k, n)
        i = np.minimum(xs.astype(int), k - 1)
        f = xs - i
        # bilinear upsampling of the coarse grid
        a = coarse[np.ix_(i, i)]
        b = coarse[np.ix_(i + 1, i)]
        c = coarse[np.ix_(i, i + 1)]
        d = coarse[np.ix_(i + 1, i + 1)]
        fy, fx = np.meshgrid(f, f, indexing="ij")
        out += amp * (a * (1 - fy) * (1 - fx) + b * fy * (1 - fx) + c * (1 - fy) * fx + d * fy * fx)
        amp *= 0.5
    return out


def main():
    if len(sys.argv) != 2:
        print("usage: make-heightmap.py OUT.png", file=sys.stderr)
        return 2
    n = 257
    rng = np.random.default_rng(20261213)
    y, x = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")  # row 0 = north
    # the ridge line wanders a little east-west
    line = 0.55 + 0.03 * np.sin(6.0 * y) + 0.015 * np.sin(17.0 * y)
    crest = 0.85 - 0.15 * np.exp(-((y - 0.3) / 0.08) ** 2)  # a saddle in the north
    ridge = crest * np.exp(-((x - line) / 0.06) ** 2)
    spurs = 0.25 * np.exp(-((x - line - 0.05) / 0.05) ** 2) * (0.5 + 0.5 * np.sin(22 * y))
    hills = fractal(n, rng)
    hills = (hills - hills.min()) / (hills.max() - hills.min())
    h = 0.75 * ridge + 0.1 * spurs + 0.18 * hills
    h = (h - h.min()) / (h.max() - h.min())
    write_png16(sys.argv[1], np.round(h * 65535).astype(np.uint16))
    return 0


if __name__ == "__main__":
    sys.exit(main())
