#!/usr/bin/env python3
"""What alpha means, read off the committed members with independent code (issue 16, item 1).

Standard library only. For every baseline member of a campaign it refits, from the member's
stored trajectory (0.5 ms bins, not the full-rate record the library fits), the deceleration
in several ways:

* PC04's alpha: A/g of a parabola z(t) on the penetration window, then A/g = alpha v0
  through the origin over the speeds (the library's P1), for fit windows starting at
  0.00 (first contact), 0.02 and 0.04 s and ending at 0.10, 0.125 and 0.15 s;
* the whole-stop reading v0/(g t_stop) for three stop thresholds (v <= 0.05 v0, the
  library's; v <= 5.6 cm/s, i.e. 0.05 x 112 cm/s at every speed; v <= 10 cm/s).

Usage: python3 docs/results/alpha_readings.py [CAMPAIGN_DIR ...] > docs/results/alpha_readings.md
(default: docs/results/reproduction and docs/results/reproduction_fast). Errors are SE over
the runs of a speed; alpha's error is the larger of those propagated and the residual
scatter of the speeds about the line through the origin (as the library's P1).
"""
import glob
import gzip
import json
import math
import os
import sys

G = 9.81
STOP_SEARCH_FROM_S = 0.01
STOP_MARGIN_S = 5e-3


def load(path):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return json.load(f)


def parabola_accel_over_g(t, z, t0, t1):
    """-2 c / g of z = a + b t + c t^2 fitted by least squares on [t0, t1]."""
    pts = [(ti, zi) for ti, zi in zip(t, z) if t0 <= ti <= t1]
    if len(pts) < 10:
        return float("nan")
    tm = sum(p[0] for p in pts) / len(pts)
    # normal equations in the centred time (better conditioned)
    s = [sum((p[0] - tm) ** k for p in pts) for k in range(5)]
    r = [sum(p[1] * (p[0] - tm) ** k for p in pts) for k in range(3)]
    a = [[s[0], s[1], s[2]], [s[1], s[2], s[3]], [s[2], s[3], s[4]]]
    # Cramer's rule for the quadratic coefficient
    def det(m):
        return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    d = det(a)
    a2 = [row[:2] + [r[i]] for i, row in enumerate(a)]
    return -2.0 * det(a2) / d / G


def t_stop(t, v, threshold):
    for ti, vi in zip(t, v):
        if ti >= STOP_SEARCH_FROM_S and vi <= threshold:
            return ti
    return float("nan")


def stat(xs):
    xs = [x for x in xs if math.isfinite(x)]
    n = len(xs)
    if n == 0:
        return float("nan"), float("nan"), 0
    m = sum(xs) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1)) if n > 1 else float("nan")
    return m, sd / math.sqrt(n), n


def origin_slope(v0s, ys, ses):
    """alpha = sum v0 y / sum v0^2 and its error: the larger of the SEs propagated and the
    residual scatter about the line (as the library's P1 does)."""
    sxx = sum(v * v for v in v0s)
    a = sum(v * y for v, y in zip(v0s, ys)) / sxx
    propagated = math.sqrt(sum((v * e) ** 2 for v, e in zip(v0s, ses))) / sxx
    sse = sum((y - a * v) ** 2 for v, y in zip(v0s, ys))
    scatter = math.sqrt(sse / (len(v0s) - 1) / sxx)
    return a, max(propagated, scatter)


def free_line(x, y):
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    b = sum((a - mx) * (c - my) for a, c in zip(x, y)) / sxx
    return my - b * mx, b


def campaign(folder):
    plan = load(os.path.join(folder, "plan.json"))
    # the variants' superseded shared-design runs are not baseline runs: only baseline here
    ids = {m["id"] for m in plan["members"] if m["variant"] == "baseline"}
    runs = {}
    for path in glob.glob(os.path.join(folder, "members", "*.json*")):
        stem = os.path.basename(path).split(".json")[0]
        if stem not in ids:
            continue
        m = load(path)
        v0 = m["member"]["v0_m_per_s"]
        runs.setdefault(v0, []).append(m)
    return runs


def main():
    folders = sys.argv[1:] or ["docs/results/reproduction", "docs/results/reproduction_fast"]
    starts = [0.0, 0.02, 0.04]
    ends = [0.10, 0.125, 0.15]
    thresholds = [("0.05 v0", None), ("5.6 cm/s", 0.056), ("10 cm/s", 0.10)]
    print("# alpha, read several ways off the committed members\n")
    print("Made by `python3 docs/results/alpha_readings.py > docs/results/alpha_readings.md`")
    print("(independent of the library: the members' stored 0.5 ms trajectories). alpha in s/cm;")
    print("± per speed: SE over the runs; on alpha: the larger of the SEs propagated and the")
    print("residual scatter about the line through the origin.\n")
    for folder in folders:
        runs = campaign(folder)
        speeds = sorted(runs)
        print(f"## {folder}\n")
        print("| v0 (cm/s) | runs | A/g window 0.02-0.15 s (± SE) | library's A/g | v0/(g t_stop), v <= 0.05 v0 | per-speed whole-stop alpha (s/cm) |")
        print("|---|---|---|---|---|---|")
        win = {}
        for v0 in speeds:
            rs = runs[v0]
            a = [parabola_accel_over_g(r["series"]["t_s"], r["series"]["depth_m"], 0.02,
                                       min(0.15, (r["summary"]["t_stop_s"] or 1e9) - STOP_MARGIN_S))
                 for r in rs]
            lib = stat([r["summary"]["accel_over_g_parabola"] for r in rs])
            ws = stat([v0 / (G * t_stop(r["series"]["t_s"], r["series"]["velocity_m_per_s"], 0.05 * v0))
                       for r in rs])
            sa = stat(a)
            win[v0] = sa
            print(f"| {100 * v0:.0f} | {len(rs)} | {sa[0]:.3f} ± {sa[1]:.3f} | {lib[0]:.3f} | "
                  f"{ws[0]:.3f} ± {ws[1]:.3f} | {ws[0] / (100 * v0):.5f} |")
        v_cm = [100 * v for v in speeds]
        a_pen, se_pen = origin_slope(v_cm, [win[v][0] for v in speeds], [win[v][1] for v in speeds])
        print(f"\nPenetration window, through the origin (PC04's alpha): **{a_pen:.5f} ± {se_pen:.5f}** "
              f"({100 * (a_pen / 0.0064 - 1):+.0f} % from PC04's 0.0064).\n")
        print("**Fit window** (alpha through the origin, s/cm; rows: window start, columns: end; the end is "
              "also held 5 ms before each run's t_stop):\n")
        print("| start \\ end | " + " | ".join(f"{e:.3f} s" for e in ends) + " |")
        print("|---|" + "---|" * len(ends))
        for s0 in starts:
            cells = []
            for e in ends:
                ys, ses = [], []
                for v0 in speeds:
                    st = stat([parabola_accel_over_g(r["series"]["t_s"], r["series"]["depth_m"], s0,
                                                     min(e, (r["summary"]["t_stop_s"] or 1e9) - STOP_MARGIN_S))
                               for r in runs[v0]])
                    ys.append(st[0])
                    ses.append(st[1])
                a, se = origin_slope(v_cm, ys, ses)
                cells.append(f"{a:.5f} ± {se:.5f}")
            print(f"| {s0:.2f} s | " + " | ".join(cells) + " |")
        print("\n**Whole stop** v0/(g t_stop) for three stop thresholds:\n")
        print("| threshold | alpha through the origin (s/cm) | free line A/g = a + b v0 | per speed, s/cm (112 … 400) |")
        print("|---|---|---|---|")
        for name, thr in thresholds:
            ys, ses = [], []
            for v0 in speeds:
                st = stat([v0 / (G * t_stop(r["series"]["t_s"], r["series"]["velocity_m_per_s"],
                                             thr if thr is not None else 0.05 * v0))
                           for r in runs[v0]])
                ys.append(st[0])
                ses.append(st[1])
            a, se = origin_slope(v_cm, ys, ses)
            c, b = free_line(v_cm, ys)
            per = ", ".join(f"{y / x:.4f}" for x, y in zip(v_cm, ys))
            print(f"| v <= {name} | {a:.5f} ± {se:.5f} | {c:+.3f} + {b:.5f} v0 | {per} |")
        a112 = win.get(1.12)
        if a112:
            print(f"\nAt 112 cm/s the window's A/g is {a112[0]:.3f} ± {a112[1]:.3f}; PC04's alpha gives "
                  f"0.0064 × 112 = 0.717.\n")


if __name__ == "__main__":
    main()
