#!/usr/bin/env python3
"""The sensitivity map's curvature, from centre points that already exist (issue 29, item 4).

Standard library only. Every scale knob of docs/results/sensitivity ran at p0/f and p0*f on
the fast beds of seeds 1-4 at five impact abscissae (20 pairs at 238 cm/s). The fast
campaign at full strength (docs/results/reproduction_fast) ran the spec's model (p0) on the
same fast beds at the same abscissae at 238 cm/s: those 20 runs are the knobs' centre point,
paired run by run. (The width knob's levels are other beds, 159 and 318 d1 wide at 72 d1;
its centre is the spec's 225 d1 bed, 71.9 d1 high: same seeds, not the same grains, so its
pairs share less. The stiffness knob's levels relax the bed 0.05 s at the new k before the
launch; the centre does not.)

Per pair, with a = ln alpha: the curvature c = a_high + a_low - 2 a_centre (0 when alpha is
a power law of p), and the local elasticities below and above p0, (a_centre - a_low)/ln f and
(a_high - a_centre)/ln f. Mean +- SE over the pairs; t = mean/SE, Student t with 19 dof;
7 knobs x 3 readings = 21 comparisons, Bonferroni at family-wise 5 %: |t| > 3.47 for c.

Usage: python3 docs/results/sensitivity/centre_points.py > docs/results/sensitivity/centre_points.md
"""
import glob
import gzip
import json
import math
import os

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def members(folder):
    for path in sorted(glob.glob(os.path.join(ROOT, folder, "members", "*.json*"))):
        opener = gzip.open if path.endswith(".gz") else open
        with opener(path, "rt") as f:
            yield json.load(f)


def alpha(r):
    return r["summary"]["accel_over_g_parabola"] / (r["member"]["v0_m_per_s"] * 100.0)


def key(r):
    m = r["member"]
    return (m["bed"]["seed"], round(m["impact_offset_m"] * 1e4))


def stat(xs):
    n = len(xs)
    m = sum(xs) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1)) if n > 1 else float("nan")
    return m, sd / math.sqrt(n), n


centre = {}
for r in members("reproduction_fast"):
    m = r["member"]
    if m["variant"] == "baseline" and abs(m["v0_m_per_s"] - 2.38) < 1e-9 and m["bed"]["seed"] <= 4:
        centre[key(r)] = alpha(r)

levels = {}
for r in members("sensitivity"):
    m = r["member"]
    c = m.get("change")
    if not c or abs(m["v0_m_per_s"] - 2.38) > 1e-9:
        continue
    if c["knob"] in ("cundall-strack-drop", "loose-bed"):
        continue
    levels.setdefault(c["knob"], {}).setdefault(c["value"], {})[key(r)] = alpha(r)

print("# Centre points of the scale knobs: is alpha a power law of each parameter?\n")
print("Made by `python3 docs/results/sensitivity/centre_points.py` from the committed members of")
print("`docs/results/sensitivity/` (the levels) and `docs/results/reproduction_fast/` (the centre:")
print("the spec's model on the same fast beds and abscissae at 238 cm/s). Per pair c = ln α_high +")
print("ln α_low − 2 ln α_centre (0 for a power law); local elasticities below and above p₀. Mean ± SE")
print("over the pairs; 21 comparisons, Bonferroni |t| > 3.47 (Student, 19 dof).\n")
print("| knob | factor f | pairs | α at p₀/f, p₀, p₀·f (s/cm) | curvature c (± SE) | t | elasticity below p₀ | above p₀ |")
print("|---|---|---|---|---|---|---|---|")
NAMES = {
    "stiffness": "k",
    "normal-damping-rate": "gamma-n",
    "tangential-damping-rate": "gamma-s",
    "grain-friction": "mu-grains",
    "wall-friction": "mu-walls",
    "projectile-mass": "mass",
    "bed-width": "width",
}
for serde_name, knob in NAMES.items():
    lv = levels.get(serde_name, {})
    if len(lv) != 2:
        continue
    lo_v, hi_v = sorted(lv)
    lo, hi = lv[lo_v], lv[hi_v]
    pairs = sorted(set(lo) & set(hi) & set(centre))
    ln_f = 0.5 * math.log(hi_v / lo_v)
    c = [math.log(hi[k]) + math.log(lo[k]) - 2 * math.log(centre[k]) for k in pairs]
    below = [(math.log(centre[k]) - math.log(lo[k])) / ln_f for k in pairs]
    above = [(math.log(hi[k]) - math.log(centre[k])) / ln_f for k in pairs]
    (cm, cse, n), (bm, bse, _), (am, ase, _) = stat(c), stat(below), stat(above)
    a = [stat([d[k] for k in pairs])[0] for d in (lo, centre, hi)]
    print(
        f"| {knob} | {math.exp(ln_f):.3f} | {n} | {a[0]:.5f}, {a[1]:.5f}, {a[2]:.5f} | "
        f"{cm:+.4f} ± {cse:.4f} | {cm / cse:+.1f} | {bm:+.3f} ± {bse:.3f} | {am:+.3f} ± {ase:.3f} |"
    )
print("\nA |t| above 3.47 says the two-level secant (the sensitivity table's elasticity) does not")
print("describe the response at p₀: the elasticity differs below and above it, and a factor")
print("extrapolated from the secant (the table's last column) is not a route.")
