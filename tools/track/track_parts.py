#!/usr/bin/python3
"""Where a run's mean tracking error (ERT) comes from, from its hpfc-sim log: the share of
the start (the first PERIOD seconds), of the recovery after an excluded area (the first
RECOVERY seconds after the reference leaves it, where an obstacle held the tool back) and
of the rest, which is what a steady delay would show (docs/tracking.md).

Usage: track_parts.py LOG.csv [--period S] [--recovery S] [--exclude X0 Y0 X1 Y1]
The excluded area is in the work frame (origin at the first row's TCP, base axes), as
the scenario's metrics.obstacle_area. Prints one JSON object; each part gives its rows,
its own mean error (mm) and its contribution to ERT (mm; the three add up to ERT), and
the rest's mean error along the path ("behind", mm: positive when the tool is late, and
"lag_ms", that over the path's speed) and across it (mm, positive to the path's left).
"""
import argparse
import json
import math
import sys

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("log")
    ap.add_argument("--period", type=float, default=10.0)
    ap.add_argument("--recovery", type=float, default=2.0)
    ap.add_argument("--exclude", type=float, nargs=4, metavar=("X0", "Y0", "X1", "Y1"))
    a = ap.parse_args()
    if not (a.period >= 0 and a.recovery >= 0 and math.isfinite(a.period + a.recovery)):
        sys.exit("track_parts.py: --period and --recovery want seconds >= 0")
    try:
        d = np.genfromtxt(a.log, delimiter=",", names=True)
    except (OSError, ValueError) as e:
        sys.exit("track_parts.py: %s: %s" % (a.log, e))
    need = ["t", "mode", "status", "track_err", "ref_x", "ref_y", "tcp_x", "tcp_y", "ref_vx", "ref_vy"]
    if d.dtype.names is None or any(k not in d.dtype.names for k in need) or d.size < 2:
        sys.exit("track_parts.py: %s: not an hpfc-sim log with data rows (%s)" % (a.log, " ".join(need)))
    t = d["t"]
    # the rows ERT counts: in contact (mode 2), status OK, outside the area
    used = (d["mode"] == 2) & (d["status"] == 0)
    inside = np.zeros(t.shape, bool)
    if a.exclude:
        x = d["ref_x"] - d["tcp_x"][0]
        y = d["ref_y"] - d["tcp_y"][0]
        x0, y0, x1, y1 = a.exclude
        inside = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
        used &= ~inside
    left = np.full(t.shape, -np.inf)  # time the reference last left the area
    last = -np.inf
    for i in range(1, t.size):
        if inside[i - 1] and not inside[i]:
            last = t[i]
        left[i] = last
    start = used & (t < t[0] + a.period)
    recov = used & ~start & (t - left < a.recovery)
    rest = used & ~start & ~recov
    n = int(used.sum())
    e = 1e3 * d["track_err"]
    out = {"log": a.log, "rows": n, "ERT": float(e[used].mean()) if n else None}
    for name, m in (("start", start), ("recovery", recov), ("rest", rest)):
        k = int(m.sum())
        out[name] = {"rows": k, "mean": float(e[m].mean()) if k else None,
                     "share": float(e[m].sum() / n) if n else None}
    vx, vy = d["ref_vx"], d["ref_vy"]
    sp = np.hypot(vx, vy)
    m = rest & (sp > 1e-9)
    if m.any():
        ex = 1e3 * (d["ref_x"] - d["tcp_x"])
        ey = 1e3 * (d["ref_y"] - d["tcp_y"])
        along = (ex * vx + ey * vy) / np.where(sp > 0, sp, 1)
        across = (ey * vx - ex * vy) / np.where(sp > 0, sp, 1)
        # the error's component along the path is how far the tool is behind (negative:
        # ahead); over the path's speed it is the lag a delay would show
        out["rest"]["behind"] = float(along[m].mean())
        out["rest"]["across"] = float(across[m].mean())
        out["rest"]["lag_ms"] = float((along[m] / sp[m]).mean())
    json.dump(out, sys.stdout, separators=(",", ":"))
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
