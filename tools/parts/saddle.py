#!/usr/bin/env python3
"""Writes the height field of sim/scenarios/freeform_raster.ini: the saddle
z = x^2 / (2 Rx) - y^2 / (2 Ry), Rx = 0.25 m, Ry = 0.12 m, sampled every 4 mm over
200 x 200 mm (51 x 51 heights, m), rows of y from -0.1 up, cells of x from -0.1 up
(docs/scenarios.md, "Part shapes"). Catmull-Rom interpolation is exact for this
quadratic inside the grid, so the part is the saddle itself there.
Usage: tools/parts/saddle.py > sim/scenarios/parts/saddle.csv"""
import sys

RX, RY, HALF, N = 0.25, 0.12, 0.1, 51


def main():
    out = sys.stdout
    for iy in range(N):
        y = -HALF + 2 * HALF * iy / (N - 1)
        row = []
        for ix in range(N):
            x = -HALF + 2 * HALF * ix / (N - 1)
            row.append("%.9f" % (x * x / (2 * RX) - y * y / (2 * RY)))
        out.write(",".join(row) + "\n")


if __name__ == "__main__":
    main()
