//! The factorial map's analysis ([`crate::reproduce::factorial`]): per cell and speed the
//! ensemble's A/g, t_stop, z_f and deceleration change (P9); per cell α as P1 computes it
//! (A/g against v₀ through the origin, unweighted); the half fraction's contrasts on ln α and
//! on ln A/g at each speed, the centre points' curvature, and the arms (the projectile's μ,
//! the grains' moment of inertia) paired with the spec cell.
//!
//! A contrast is a linear combination Σ cᵢ ln yᵢ of the cells' ensemble means, its variance
//! taken as Σ (cᵢ sᵢ / yᵢ)² (first order, the cells as independent: no two share a run, but
//! cells of the same packing and height drop on the same beds, whose correlation this
//! neglects) with a Welch–Satterthwaite count of degrees of freedom; every t is read against
//! Student's t at that count with a Bonferroni correction over all the comparisons the
//! summary reports.

use serde::{Deserialize, Serialize};

use crate::reproduce::campaign_dir::missing_ids;
use crate::reproduce::ensemble::Group;
use crate::reproduce::factorial::{FactorialCell, FACTORS, GRAIN_FRICTIONS, MODE};
use crate::reproduce::pc04::{PC04_ALPHA_S_PER_CM, V238};
use crate::reproduce::plan::Plan;
use crate::reproduce::provenance::Provenance;
use crate::reproduce::result::MemberResult;
use crate::stats::distributions::student_t_quantile;
use crate::stats::line::{line_fit, origin_fit, LineFit};
use crate::stats::summary::Stat;

/// P1's band on α, s/cm (PC04's 0.0064 ± 0.0010).
pub const P1_BAND_S_PER_CM: [f64; 2] = [0.0054, 0.0074];

/// One cell at one speed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellSpeed {
    /// Impact speed, cm/s.
    pub v0_cm_per_s: f64,
    /// Runs.
    pub runs: usize,
    /// A/g of the penetration-window parabola over the runs.
    pub accel_over_g: Stat,
    /// Stopping time over the runs that stopped, s.
    pub t_stop_s: Stat,
    /// Final depth (z_f at the record's end), cm.
    pub depth_final_cm: Stat,
    /// The deceleration's change between the window's halves, A₂/A₁ − 1 (P9), over the runs.
    pub deceleration_change: Option<Stat>,
}

/// One cell over its speeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellSummary {
    /// Its id in member ids (`cell±±±±`, or `mupX` for a projectile arm).
    pub name: String,
    /// What its beds and drops are.
    pub cell: FactorialCell,
    /// Its beds' bulk area fraction over the runs.
    pub phi_bulk: Stat,
    /// Its beds' height (half-bulk profile), d₁, over the runs.
    pub height_d1: Stat,
    /// Per speed, in increasing v₀.
    pub speeds: Vec<CellSpeed>,
    /// α = Σ v₀ A/g / Σ v₀² (P1's unweighted line through the origin), s/cm; NaN without
    /// every planned speed or with fewer than three (a projectile arm, 238 cm/s only).
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub alpha_s_per_cm: f64,
    /// Its SE from the speeds' SEs (sampling only), s/cm.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub alpha_se: f64,
    /// Whether α lies in P1's band ([`P1_BAND_S_PER_CM`]).
    pub p1_in_band: bool,
    /// A/g against v₀ with an intercept (least squares over the speeds' means).
    pub free_intercept: Option<LineFit>,
}

/// A contrast between cells, or a paired change.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contrast {
    /// What it estimates.
    pub name: String,
    /// The response: `ln alpha`, or `ln A/g at V cm/s`.
    pub response: String,
    /// The estimate (a difference of logarithms: ≈ relative change).
    pub estimate: f64,
    /// Its SE.
    pub se: f64,
    /// Degrees of freedom of the SE (Welch–Satterthwaite, or pairs − 1).
    pub dof: f64,
    /// estimate / SE.
    pub t: f64,
    /// Whether |t| exceeds Student's quantile at 1 − 0.05/(2 · comparisons).
    pub resolved_bonferroni: bool,
}

/// The factorial map's `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FactorialSummary {
    /// `factorial`.
    pub mode: String,
    /// The factors, in coded order.
    pub factors: Vec<String>,
    /// The design's cells, then the arms beside it (the projectile's μ, the grains' inertia).
    pub cells: Vec<CellSummary>,
    /// Main effects and the aliased two-factor interactions on ln α, then the main effects
    /// on ln A/g at each speed.
    pub effects: Vec<Contrast>,
    /// Centre point minus the mean of the corners, on ln α, at each tangential law.
    pub curvature: Vec<Contrast>,
    /// The arms beside the design (the projectile's μ, the grains' moment of inertia)
    /// against the spec cell, paired by bed and abscissa, ln A/g at 238 cm/s.
    pub arms: Vec<Contrast>,
    /// Comparisons in the Bonferroni family (every contrast above).
    pub comparisons: usize,
    /// PC04's α, s/cm.
    pub pc04_alpha_s_per_cm: f64,
    /// Members planned.
    pub members_planned: usize,
    /// Members collected.
    pub members_done: usize,
    /// Ids of the members without a result.
    pub missing: Vec<String>,
    /// Where it ran.
    pub provenance: Provenance,
}

/// A term of a linear combination: coefficient and the ensemble it weighs.
struct Term {
    coefficient: f64,
    value: f64,
    variance: f64,
    dof: f64,
}

/// The variance of a sum of independent parts `(variance, dof)` and its
/// Welch–Satterthwaite degrees of freedom.
fn welch_satterthwaite(parts: &[(f64, f64)]) -> (f64, f64) {
    let var: f64 = parts.iter().map(|p| p.0).sum();
    (
        var,
        var * var / parts.iter().map(|(v, d)| v * v / d).sum::<f64>(),
    )
}

/// Σ c ln y over `terms`, its SE (first order) and Welch–Satterthwaite dof.
fn combine(terms: &[Term]) -> (f64, f64, f64) {
    let estimate = terms.iter().map(|t| t.coefficient * t.value.ln()).sum();
    let parts: Vec<(f64, f64)> = terms
        .iter()
        .map(|t| ((t.coefficient / t.value).powi(2) * t.variance, t.dof))
        .collect();
    let (var, dof) = welch_satterthwaite(&parts);
    (estimate, var.sqrt(), dof)
}

/// The α term of a cell: α and its sampling variance, with dof.
fn alpha_term(cell: &CellSummary, coefficient: f64) -> Term {
    let sxx: f64 = cell.speeds.iter().map(|s| s.v0_cm_per_s.powi(2)).sum();
    let parts: Vec<(f64, f64)> = cell
        .speeds
        .iter()
        .map(|s| {
            let w = s.v0_cm_per_s / sxx;
            (
                (w * s.accel_over_g.sem()).powi(2),
                s.accel_over_g.n as f64 - 1.0,
            )
        })
        .collect();
    let (variance, dof) = welch_satterthwaite(&parts);
    Term {
        coefficient,
        value: cell.alpha_s_per_cm,
        variance,
        dof,
    }
}

/// The A/g term of a cell at `v0_cm`.
fn speed_term(cell: &CellSummary, v0_cm: f64, coefficient: f64) -> Option<Term> {
    let s = cell
        .speeds
        .iter()
        .find(|s| (s.v0_cm_per_s - v0_cm).abs() < 0.5)?;
    Some(Term {
        coefficient,
        value: s.accel_over_g.mean,
        variance: s.accel_over_g.sem().powi(2),
        dof: s.accel_over_g.n as f64 - 1.0,
    })
}

/// A contrast without its verdict.
fn contrast(name: String, response: String, (estimate, se, dof): (f64, f64, f64)) -> Contrast {
    Contrast {
        name,
        response,
        estimate,
        se,
        dof,
        t: estimate / se,
        resolved_bonferroni: false,
    }
}

/// The cell's summary from its runs (`speeds`: the planned speeds, m/s).
fn cell_summary(cell: FactorialCell, runs: &[&MemberResult], speeds: &[f64]) -> CellSummary {
    let per_speed: Vec<CellSpeed> = speeds
        .iter()
        .filter_map(|&v0| {
            let at: Vec<&MemberResult> = runs
                .iter()
                .copied()
                .filter(|r| r.member.v0_m_per_s == v0)
                .collect();
            if at.is_empty() {
                return None;
            }
            let g = Group::new(&at);
            Some(CellSpeed {
                v0_cm_per_s: v0 * 100.0,
                runs: g.runs,
                accel_over_g: g.accel_over_g,
                t_stop_s: g.t_stop_s,
                depth_final_cm: Stat::of(at.iter().map(|r| 100.0 * r.summary.depth_final_m)),
                deceleration_change: g.deceleration.as_ref().map(|d| d.change),
            })
        })
        .collect();
    let complete = per_speed.len() == speeds.len() && speeds.len() >= 3;
    let x: Vec<f64> = per_speed.iter().map(|s| s.v0_cm_per_s).collect();
    let y: Vec<f64> = per_speed.iter().map(|s| s.accel_over_g.mean).collect();
    let sem: Vec<f64> = per_speed.iter().map(|s| s.accel_over_g.sem()).collect();
    // P1's own line through the origin (its slope; the SE below is the sampling part only)
    let alpha = if complete {
        origin_fit(&x, &y, &sem).0
    } else {
        f64::NAN
    };
    let mut summary = CellSummary {
        name: cell.name(),
        cell,
        phi_bulk: Stat::of(runs.iter().map(|r| r.bed.area_fraction_bulk)),
        height_d1: Stat::of(runs.iter().map(|r| r.bed.height_over_d1)),
        speeds: per_speed,
        alpha_s_per_cm: alpha,
        alpha_se: f64::NAN,
        p1_in_band: (P1_BAND_S_PER_CM[0]..=P1_BAND_S_PER_CM[1]).contains(&alpha),
        free_intercept: if x.len() >= 3 { line_fit(&x, &y) } else { None },
    };
    if complete {
        summary.alpha_se = alpha_term(&summary, 1.0).variance.sqrt();
    }
    summary
}

/// The summary of a factorial campaign from its finished members.
pub fn summarize_factorial(
    plan: &Plan,
    results: &[MemberResult],
    provenance: Provenance,
) -> FactorialSummary {
    let mut cells_planned: Vec<(FactorialCell, Vec<f64>)> = Vec::new();
    for m in &plan.members {
        let Some(cell) = m.cell else { continue };
        match cells_planned.iter_mut().find(|(c, _)| *c == cell) {
            Some((_, speeds)) if !speeds.contains(&m.v0_m_per_s) => speeds.push(m.v0_m_per_s),
            Some(_) => {}
            None => cells_planned.push((cell, vec![m.v0_m_per_s])),
        }
    }
    let cells: Vec<CellSummary> = cells_planned
        .into_iter()
        .map(|(cell, mut speeds)| {
            speeds.sort_by(f64::total_cmp);
            let runs: Vec<&MemberResult> = results
                .iter()
                .filter(|r| r.member.cell == Some(cell))
                .collect();
            cell_summary(cell, &runs, &speeds)
        })
        .collect();
    let mut effects = design_contrasts(&cells);
    let mut curvature = centre_contrasts(&cells);
    let mut arms = paired_arms(&cells, results);
    let comparisons = effects.len() + curvature.len() + arms.len();
    for c in effects
        .iter_mut()
        .chain(curvature.iter_mut())
        .chain(arms.iter_mut())
    {
        let q = if c.dof >= 1.0 {
            student_t_quantile(1.0 - 0.05 / (2.0 * comparisons as f64), c.dof)
        } else {
            f64::NAN
        };
        c.resolved_bonferroni = c.t.abs() > q;
    }
    FactorialSummary {
        mode: MODE.into(),
        factors: FACTORS.iter().map(|f| f.to_string()).collect(),
        members_planned: plan.members.len(),
        members_done: results.len(),
        missing: missing_ids(plan, results),
        cells,
        effects,
        curvature,
        arms,
        comparisons,
        pc04_alpha_s_per_cm: PC04_ALPHA_S_PER_CM,
        provenance,
    }
}

/// The corners (the half fraction's cells) with complete α.
fn corners(cells: &[CellSummary]) -> Vec<(&CellSummary, [i8; 4])> {
    cells
        .iter()
        .filter_map(|c| {
            let coded = c.cell.coded?;
            (coded.iter().all(|&l| l != 0) && c.alpha_s_per_cm.is_finite()).then_some((c, coded))
        })
        .collect()
}

/// Main effects (ln α and ln A/g per speed) and the aliased two-factor interactions on
/// ln α, when all eight corners are complete.
fn design_contrasts(cells: &[CellSummary]) -> Vec<Contrast> {
    let corners = corners(cells);
    if corners.len() != 8 {
        return Vec::new();
    }
    let sign = |coded: &[i8; 4], cols: &[usize]| -> f64 {
        cols.iter().map(|&j| coded[j] as f64).product::<f64>() / 4.0
    };
    let letter = |j: usize| ["A", "B", "C", "D"][j];
    let mut out = Vec::new();
    let mut columns: Vec<(String, Vec<usize>)> =
        (0..4).map(|j| (FACTORS[j].to_string(), vec![j])).collect();
    for (a, b, c, d) in [(0, 1, 2, 3), (0, 2, 1, 3), (0, 3, 1, 2)] {
        columns.push((
            format!(
                "{}{} = -{}{} (aliased)",
                letter(a),
                letter(b),
                letter(c),
                letter(d)
            ),
            vec![a, b],
        ));
    }
    for (name, cols) in &columns {
        let terms: Vec<Term> = corners
            .iter()
            .map(|(cell, coded)| alpha_term(cell, sign(coded, cols)))
            .collect();
        out.push(contrast(name.clone(), "ln alpha".into(), combine(&terms)));
    }
    let speeds: Vec<f64> = corners[0].0.speeds.iter().map(|s| s.v0_cm_per_s).collect();
    for v in speeds {
        for (name, cols) in columns.iter().take(4) {
            let terms: Option<Vec<Term>> = corners
                .iter()
                .map(|(cell, coded)| speed_term(cell, v, sign(coded, cols)))
                .collect();
            if let Some(terms) = terms {
                out.push(contrast(
                    name.clone(),
                    format!("ln A/g at {v:.0} cm/s"),
                    combine(&terms),
                ));
            }
        }
    }
    out
}

/// Each centre point against the mean of the four corners at its tangential law, on ln α.
fn centre_contrasts(cells: &[CellSummary]) -> Vec<Contrast> {
    let corners = corners(cells);
    cells
        .iter()
        .filter(|c| c.cell.coded.is_some_and(|k| k[0] == 0) && c.alpha_s_per_cm.is_finite())
        .filter_map(|centre| {
            let law = centre.cell.coded?[1];
            let same: Vec<&CellSummary> = corners
                .iter()
                .filter(|(_, k)| k[1] == law)
                .map(|(c, _)| *c)
                .collect();
            if same.len() != 4 {
                return None;
            }
            let mut terms = vec![alpha_term(centre, 1.0)];
            terms.extend(same.iter().map(|c| alpha_term(c, -0.25)));
            Some(contrast(
                format!(
                    "curvature: centre minus corners, {}",
                    if law > 0 { "Cundall-Strack" } else { "viscous" }
                ),
                "ln alpha".into(),
                combine(&terms),
            ))
        })
        .collect()
}

/// Each arm (the projectile's μ, the grains' inertia) against the spec cell at 238 cm/s,
/// paired by bed and abscissa: mean ± SE over the pairs of ln(A_arm / A_spec).
fn paired_arms(cells: &[CellSummary], results: &[MemberResult]) -> Vec<Contrast> {
    let spec = FactorialCell::at([-1, -1, -1, 1]);
    let at_238 = |cell: FactorialCell| -> Vec<&MemberResult> {
        results
            .iter()
            .filter(|r| r.member.cell == Some(cell) && r.member.v0_m_per_s == V238)
            .collect()
    };
    let base = at_238(spec);
    cells
        .iter()
        .filter(|c| c.cell.coded.is_none())
        .filter_map(|arm| {
            let ratios: Vec<f64> = at_238(arm.cell)
                .iter()
                .filter_map(|r| {
                    let partner = base.iter().find(|b| {
                        b.member.bed == r.member.bed
                            && b.member.impact_offset_m == r.member.impact_offset_m
                    })?;
                    Some(
                        (r.summary.accel_over_g_parabola / partner.summary.accel_over_g_parabola)
                            .ln(),
                    )
                })
                .collect();
            let s = Stat::of(ratios);
            (s.n >= 2).then(|| {
                contrast(
                    if arm.cell.grain_inertia_factor != 1.0 {
                        format!(
                            "grain inertia {:.2} m R^2 (solid disk 0.50), same mass",
                            0.5 * arm.cell.grain_inertia_factor
                        )
                    } else {
                        format!(
                            "projectile mu {:.2} (grains {:.2})",
                            arm.cell.projectile_friction, GRAIN_FRICTIONS[0]
                        )
                    },
                    "ln A/g at 238 cm/s, paired".into(),
                    (s.mean, s.sem(), s.n as f64 - 1.0),
                )
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stat(mean: f64, sem: f64, n: usize) -> Stat {
        Stat {
            mean,
            std: sem * (n as f64).sqrt(),
            n,
        }
    }

    /// A cell whose A/g is exactly `alpha` v₀ at 112, 238 and 400 cm/s, SE 1 % of it.
    fn ideal(coded: [i8; 4], alpha: f64) -> CellSummary {
        let speeds = [112.0, 238.0, 400.0]
            .map(|v| CellSpeed {
                v0_cm_per_s: v,
                runs: 8,
                accel_over_g: stat(alpha * v, 0.01 * alpha * v, 8),
                t_stop_s: stat(0.2, 0.01, 8),
                depth_final_cm: stat(10.0, 0.1, 8),
                deceleration_change: None,
            })
            .to_vec();
        CellSummary {
            name: String::new(),
            cell: FactorialCell::at(coded),
            phi_bulk: stat(0.84, 0.0, 8),
            height_d1: stat(72.0, 0.0, 8),
            speeds,
            alpha_s_per_cm: alpha,
            alpha_se: f64::NAN,
            p1_in_band: false,
            free_intercept: None,
        }
    }

    #[test]
    fn the_contrasts_recover_known_effects_and_ignore_the_aliased_three_factor_terms() {
        // ln α = ln 0.0045 + 0.10 A + 0.04 C − 0.06 D + 0.03 AB, nothing else
        let truth = |k: [i8; 4]| {
            let [a, b, c, d] = k.map(f64::from);
            (0.0045f64.ln() + 0.10 * a + 0.04 * c - 0.06 * d + 0.03 * a * b).exp()
        };
        let cells: Vec<CellSummary> = FactorialCell::design()
            .iter()
            .map(|c| ideal(c.coded.unwrap(), truth(c.coded.unwrap())))
            .collect();
        let effects = design_contrasts(&cells);
        assert_eq!(effects.len(), 7 + 4 * 3);
        // an effect is the change from the low to the high level: twice the coefficient
        let want = [0.20, 0.0, 0.08, -0.12, 0.06, 0.0, 0.0];
        for (e, w) in effects.iter().zip(want) {
            assert!(
                (e.estimate - w).abs() < 1e-12,
                "{}: {} vs {w}",
                e.name,
                e.estimate
            );
            assert!(e.se > 0.0 && e.dof > 7.0, "{}", e.name);
        }
        // the per-speed effects see the same (A/g proportional to v0 here)
        for e in &effects[7..] {
            let j = FACTORS.iter().position(|f| *f == e.name).unwrap();
            assert!(
                (e.estimate - want[j]).abs() < 1e-12,
                "{} {}",
                e.name,
                e.response
            );
        }
        // centre points on the plane: every term sums to zero over the four corners of
        // one B level, so a response without curvature gives none
        let curvature = centre_contrasts(&cells);
        assert_eq!(curvature.len(), 2);
        for c in &curvature {
            assert!(c.estimate.abs() < 1e-12, "{}: {}", c.name, c.estimate);
        }
        // the SE: eight corners, each ln α with SE 1 % (every speed 1 %, fully correlated in
        // the weights: SE of α = 1 % x sqrt(sum w^2 v^2)/(sum w v) < 1 %)
        let a = &effects[0];
        assert!(a.se < 0.01 && a.se > 0.002, "{}", a.se);
    }

    #[test]
    fn a_cell_missing_a_speed_has_no_alpha_and_stops_the_contrasts() {
        let mut cells: Vec<CellSummary> = FactorialCell::design()
            .iter()
            .map(|c| ideal(c.coded.unwrap(), 0.0045))
            .collect();
        cells[3].alpha_s_per_cm = f64::NAN;
        assert!(design_contrasts(&cells).is_empty());
        assert!(!cells[0].p1_in_band);
    }
}
