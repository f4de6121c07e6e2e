"""Independent recomputation of the factorial map's numbers from its committed members.

    python3 docs/results/factorial/recompute.py

Reads members/*.json only (not summary.json's statistics) and recomputes, by its own code:
per cell and speed the mean and SE of A/g; per cell alpha = sum v A / sum v^2 and its
propagated SE; the main effects and aliased interactions on ln alpha; the centre points'
curvature; the arms' paired changes (projectile mu, grain inertia). Then compares each with summary.json
(relative difference below 1e-9) and checks the spec cell against the fast campaign
(docs/results/reproduction_fast, other beds) at the same three speeds. Exits 1 on a
mismatch.
"""
import glob
import gzip
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def load(path):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return json.load(f)


def mean_se(xs):
    n = len(xs)
    m = sum(xs) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (n - 1))
    return m, sd / math.sqrt(n), n


runs = [load(p) for p in glob.glob(os.path.join(HERE, "members", "*.json*"))]
summary = load(os.path.join(HERE, "summary.json"))
cells = {}
for r in runs:
    cell = r["member"]["cell"]
    key = json.dumps(cell, sort_keys=True)
    v = round(r["member"]["v0_m_per_s"] * 100)
    cells.setdefault(key, {}).setdefault(v, []).append(r)

bad = []


def check(what, ours, theirs):
    if not math.isclose(ours, theirs, rel_tol=1e-9, abs_tol=1e-15):
        bad.append(f"{what}: recomputed {ours!r}, summary.json {theirs!r}")


alpha = {}
for s in summary["cells"]:
    key = json.dumps(s["cell"], sort_keys=True)
    per = cells[key]
    speeds = sorted(per)
    stats = {v: mean_se([r["summary"]["accel_over_g_parabola"] for r in per[v]]) for v in speeds}
    for row in s["speeds"]:
        m, se, n = stats[round(row["v0_cm_per_s"])]
        check(f"{s['name']} A/g mean at {row['v0_cm_per_s']}", m, row["accel_over_g"]["mean"])
        check(f"{s['name']} A/g SE", se, row["accel_over_g"]["std"] / math.sqrt(row["accel_over_g"]["n"]))
    if len(speeds) >= 3:
        sxx = sum(v * v for v in speeds)
        a = sum(v * stats[v][0] for v in speeds) / sxx
        var = sum((v / sxx * stats[v][1]) ** 2 for v in speeds)
        check(f"{s['name']} alpha", a, s["alpha_s_per_cm"])
        check(f"{s['name']} alpha SE", math.sqrt(var), s["alpha_se"])
        if s["cell"].get("coded"):
            alpha[tuple(s["cell"]["coded"])] = (a, var)

corners = {k: v for k, v in alpha.items() if 0 not in k}
assert len(corners) == 8 and all(k[0] * k[1] * k[2] * k[3] == -1 for k in corners)
columns = [[0], [1], [2], [3], [0, 1], [0, 2], [0, 3]]
for cols, row in zip(columns, summary["effects"][:7]):
    sign = lambda k: math.prod(k[j] for j in cols) / 4
    est = sum(sign(k) * math.log(a) for k, (a, _) in corners.items())
    se = math.sqrt(sum((sign(k) / a) ** 2 * var for k, (a, var) in corners.items()))
    check(row["name"], est, row["estimate"])
    check(row["name"] + " SE", se, row["se"])
    print(f"{row['name']:48s} ln alpha {est:+.4f} ± {se:.4f}  ({100 * math.expm1(est):+.1f} %)")
for law, row in zip([-1, 1], summary["curvature"]):
    centre = alpha[(0, law, 0, 0)]
    same = [v for k, v in corners.items() if k[1] == law]
    est = math.log(centre[0]) - sum(math.log(a) for a, _ in same) / 4
    se = math.sqrt(centre[1] / centre[0] ** 2 + sum(var / a ** 2 for a, var in same) / 16)
    check(row["name"], est, row["estimate"])
    print(f"{row['name']:48s} {est:+.4f} ± {se:.4f}")

# the arms (the projectile's mu, the grains' inertia), paired by bed and abscissa with the
# spec cell at 238 cm/s; an arm is told by what differs from the spec cell
spec_key = next(s["cell"] for s in summary["cells"] if s["cell"].get("coded") == [-1, -1, -1, 1])
spec = [r for r in runs if r["member"]["cell"] == spec_key and round(r["member"]["v0_m_per_s"] * 100) == 238]
arms = [s["cell"] for s in summary["cells"] if s["cell"].get("coded") is None]
for cell, row in zip(arms, summary["arms"]):
    arm = [r for r in runs if r["member"]["cell"] == cell]
    ratios = []
    for r in arm:
        (p,) = [b for b in spec if b["member"]["bed"] == r["member"]["bed"] and b["member"]["impact_offset_m"] == r["member"]["impact_offset_m"]]
        ratios.append(math.log(r["summary"]["accel_over_g_parabola"] / p["summary"]["accel_over_g_parabola"]))
    m, se, n = mean_se(ratios)
    check(row["name"], m, row["estimate"])
    check(row["name"] + " SE", se, row["se"])
    print(f"{row['name']:48s} {m:+.4f} ± {se:.4f} over {n} pairs")

# cells with the same packing and height (A, D) drop on the same beds at the same abscissae:
# the correlation of their runs' residuals (ln A/g about the cell-speed mean) says how far the
# contrasts' independent-ensemble SEs are off
resid = {}
for key, per in cells.items():
    if json.loads(key).get("coded") is None:
        continue  # the arms are paired with the spec cell by design
    for v, rs in per.items():
        lm = sum(math.log(r["summary"]["accel_over_g_parabola"]) for r in rs) / len(rs)
        for r in rs:
            site = (json.dumps(r["member"]["bed"], sort_keys=True), r["member"]["impact_offset_m"], v)
            resid.setdefault(site, []).append((key, math.log(r["summary"]["accel_over_g_parabola"]) - lm))
pairs = [(a[1], b[1]) for runs_at in resid.values() for i, a in enumerate(runs_at) for b in runs_at[i + 1:]]
mx = sum(a for a, _ in pairs) / len(pairs)
my = sum(b for _, b in pairs) / len(pairs)
cov = sum((a - mx) * (b - my) for a, b in pairs)
corr = cov / math.sqrt(sum((a - mx) ** 2 for a, _ in pairs) * sum((b - my) ** 2 for _, b in pairs))
print(f"runs of two design cells sharing a bed and an abscissa: {len(pairs)} pairs, residual correlation {corr:+.2f}")

# the spec cell against the fast campaign's baseline at the same speeds (other beds, 15 000
# grains against about 15 060): a consistency check, Welch t per speed
fast = os.path.join(HERE, "..", "reproduction_fast")
fast_plan = load(os.path.join(fast, "plan.json"))
in_stats = {m["id"] for m in fast_plan["members"] if m["variant"] == "baseline"}
base = {}
for p in glob.glob(os.path.join(fast, "members", "*.json*")):
    r = load(p)
    if r["member"]["id"] in in_stats:
        base.setdefault(round(r["member"]["v0_m_per_s"] * 100), []).append(r["summary"]["accel_over_g_parabola"])
spec_cell = cells[json.dumps(next(s["cell"] for s in summary["cells"] if s["cell"].get("coded") == [-1, -1, -1, 1]), sort_keys=True)]
for v in (112, 238, 400):
    m1, se1, n1 = mean_se([r["summary"]["accel_over_g_parabola"] for r in spec_cell[v]])
    m2, se2, n2 = mean_se(base[v])
    t = (m1 - m2) / math.hypot(se1, se2)
    print(f"spec cell vs reproduction_fast at {v} cm/s: {m1:.3f} ± {se1:.3f} ({n1}) vs {m2:.3f} ± {se2:.3f} ({n2}); t = {t:+.2f}")

if bad:
    print("MISMATCH:\n" + "\n".join(bad))
    sys.exit(1)
print("every recomputed number agrees with summary.json")
