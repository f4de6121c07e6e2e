#!/usr/bin/env python3
"""PC04's tangential-law claim judged: "Simulations with a more realistic form for F_s yielded
results not significantly different from our simple form" (issue 29, the last PC04 claim
without a row).

Standard library only. The sensitivity study's `cs-drop` knob dropped the projectile under
PC04's viscous law and under the same law with a Cundall-Strack spring (k_t = 2k/7, static
friction) on the same 4 beds x 5 abscissae at 238 cm/s (20 pairs). "Not different" is judged
with the project's equivalence margins for "the same ensembles" (docs/coarse_dt_margins.md,
committed 2026-12-17 08:54 UTC, before any cs-drop run, 17:49 UTC): +-2 % on A/g, z_f and
t_stop, TOST at 0.05 (the 90 % interval of the paired relative change inside the margin).
Applying those margins to this claim is a choice made after the cs-drop numbers existed;
it is said here, and the margins themselves were not changed.

Per pair d = x_CS / x_viscous - 1; mean +- SE over the pairs, Student t with n - 1 dof.
Verdicts: `equivalent` (90 % interval inside +-2 %), `differs` (95 % interval outside it
entirely), else `not shown either way`.

Usage: python3 docs/results/sensitivity/tangential_law.py > docs/results/sensitivity/tangential_law.md
"""
import glob
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
MARGIN = 0.02
# Student t quantiles at 19 dof (the 20 pairs): 0.95 and 0.975
T95, T975 = 1.729133, 2.093024

pairs = {}
for path in sorted(glob.glob(os.path.join(HERE, "members", "*cs-drop*.json"))):
    with open(path) as f:
        r = json.load(f)
    m = r["member"]
    site = (m["bed"]["seed"], m["impact_offset_m"], m["v0_m_per_s"])
    pairs.setdefault(site, {})["cs" if m["change"]["value"] > 0 else "viscous"] = r["summary"]

print("# PC04's tangential-law claim, judged\n")
print("Made by `python3 docs/results/sensitivity/tangential_law.py` from the committed members of the")
print("`cs-drop` knob (238 cm/s, PC04's viscous law against a Cundall-Strack spring k_t = 2k/7, same")
print("beds and abscissae). Margin +-2 % (docs/coarse_dt_margins.md, committed before these runs; its")
print("use for this claim chosen afterwards). Every +- is an SE over the pairs.\n")
print("| observable | pairs | paired change (± SE) | 90 % interval | verdict at ±2 % |")
print("|---|---|---|---|---|")
for field, label in [
    ("accel_over_g_parabola", "A/g, penetration-window parabola"),
    ("depth_final_m", "z_f"),
    ("t_stop_s", "t_stop"),
]:
    d = [
        p["cs"][field] / p["viscous"][field] - 1.0
        for p in pairs.values()
        if len(p) == 2 and p["cs"].get(field) and p["viscous"].get(field)
    ]
    n = len(d)
    assert n == 20, f"{field}: {n} pairs"
    mean = sum(d) / n
    se = math.sqrt(sum((x - mean) ** 2 for x in d) / (n - 1)) / math.sqrt(n)
    lo90, hi90 = mean - T95 * se, mean + T95 * se
    lo95, hi95 = mean - T975 * se, mean + T975 * se
    if -MARGIN < lo90 and hi90 < MARGIN:
        verdict = "equivalent"
    elif hi95 < -MARGIN or lo95 > MARGIN:
        verdict = "**differs**"
    else:
        verdict = "not shown either way"
    print(f"| {label} | {n} | {100 * mean:+.1f} ± {100 * se:.1f} % | {100 * lo90:+.1f} to {100 * hi90:+.1f} % | {verdict} |")
print(
    "\nThe factorial map (docs/results/factorial) agrees in direction over other settings: the\n"
    "Cundall-Strack drop's main effect on alpha is -13.7 +- 0.7 % averaged over packing, mu and height."
)
