//! Fig. 5: the normal-force distribution P(F, t) at 112 cm/s, and its crossover F* against
//! v₀ in three readings with their weighted lines.

use dem_scenarios::analysis::force_pdf::MIN_COUNT;
use dem_scenarios::reproduce::ensemble::{bins_from_counts, weighted_line_fit, Group};
use dem_scenarios::reproduce::plan::V112;
use dem_scenarios::reproduce::table::{ReproduceSummary, SpeedRow};

use super::select::baseline;
use crate::figures::panel::{CurveStyle, Panel, Rule, RuleLabel, SeriesLabelPosition};

/// The two panels: P(F) and F*(v₀).
pub fn panels(all: &[Group], summary: &ReproduceSummary) -> Vec<Panel> {
    vec![pdf_panel(all), f_star_panel(summary)]
}

/// A p-value as text: "n/a", "< 1e-300", `1.2e-5` below 1e-3, else three decimals.
fn p_text(p: Option<f64>) -> String {
    p.map_or("n/a".into(), |v| {
        if v < 1e-300 {
            "< 1e-300".into()
        } else if v < 1e-3 {
            format!("{v:.1e}")
        } else {
            format!("{v:.3}")
        }
    })
}

/// ln P(F) at each sampling time of the 112 cm/s ensemble (bins with enough counts), the
/// likelihood F* marked, and a note of the t2–t3 tests.
fn pdf_panel(all: &[Group]) -> Panel {
    let mut p = Panel::new(
        "P(F, t) at 112 cm/s, pooled (bins with >= 10 counts)",
        "F (mN)",
        "ln P (1/mN)",
    );
    let Some(g) = baseline(all, V112) else {
        return p;
    };
    for (k, pdf) in g.pdfs.iter().enumerate() {
        let pts: Vec<(f64, f64)> = bins_from_counts(&pdf.counts)
            .iter()
            .filter(|b| b.count >= MIN_COUNT)
            .map(|b| (b.force_mn, b.density_per_mn.ln()))
            .collect();
        p.curve(
            format!(
                "t = {:.2} s ({} contacts, F* {})",
                pdf.t_s,
                pdf.contacts,
                pdf.likelihood
                    .map_or("n/a".into(), |f| format!("{:.1} mN", f.f_star_mn))
            ),
            k,
            CurveStyle::DOTS,
            pts,
        );
    }
    if let Some(l) = g.pdf_penetration.as_ref().and_then(|q| q.likelihood) {
        // in the legend: a label beside the rule's top went under the legend box
        p.rules.push(Rule {
            label: RuleLabel::Legend(format!("F* = {:.1} mN (likelihood, t2+t3)", l.f_star_mn)),
            ..Rule::mark(l.f_star_mn, "")
        });
    }
    let tail = g.tail_change_t2_t3.map_or("n/a".into(), |t| {
        format!(
            "{:.1} -> {:.1} mN ({:+.1} ± {:.1} % SE)",
            t.scale_t2_mn,
            t.scale_t3_mn,
            100.0 * t.change,
            100.0 * t.change_se.unwrap_or(f64::NAN)
        )
    });
    // ln P falls to the right: the lower left is empty
    p.note(
        format!(
            "{} runs{}; KS p of t2 vs t3:\n{} with the runs as samples,\n{} counting each force;\ntail scale t2 -> t3: {tail}",
            g.runs,
            if g.runs < 5 {
                " (too few for these tests to mean much)"
            } else {
                ""
            },
            p_text(g.ks_p_value_t2_t3_runs),
            p_text(g.ks_p_value_t2_t3)
        ),
        true,
    );
    p
}

/// A reading of F* in the per-speed table: the value and its bootstrap SD, mN.
type Reading = fn(&SpeedRow) -> (Option<f64>, Option<f64>);

/// The three readings of F*: name, colour, and where the table holds them.
const READINGS: [(&str, usize, Reading); 3] = [
    ("maximum likelihood (P7)", 0, |r| {
        (r.f_star_likelihood_mn, r.f_star_likelihood_err_mn)
    }),
    ("breakpoint, 10-count cut", 2, |r| {
        (r.f_star_mn, r.f_star_err_mn)
    }),
    ("inflection (PC04's reading)", 3, |r| {
        (r.f_star_inflection_mn, r.f_star_inflection_err_mn)
    }),
];

/// F* against v₀ in each reading (± bootstrap SD) with its weighted line, PC04's slope, and
/// the runs per speed in a note.
fn f_star_panel(summary: &ReproduceSummary) -> Panel {
    let fewest = summary.speeds.iter().map(|r| r.runs).min().unwrap_or(0);
    let mut s = Panel::new(
        &format!(
            "F* vs v0 (P(F) pooled over t2 and t3; ± bootstrap SD over the runs){}",
            if fewest < 5 {
                format!("; {fewest} runs at some speed: bars and slopes there are not estimates")
            } else {
                String::new()
            }
        ),
        "v0 (cm/s)",
        "F* (mN)",
    );
    // the legend in the headroom above the points (upper right), the note in the upper left:
    // the lower right holds the inflection points and PC04's line
    s.legend_at(SeriesLabelPosition::UpperRight);
    for (name, colour, read) in READINGS {
        add_reading(&mut s, summary, name, colour, read);
    }
    // PC04's slope through the inflection points' mean, for the eye
    let vmax = summary
        .speeds
        .iter()
        .map(|r| r.v0_cm_per_s)
        .fold(0.0, f64::max);
    s.curve(
        "PC04: slope 0.047 mN s/cm (through the origin)",
        1,
        CurveStyle::Solid,
        vec![(0.0, 0.0), (vmax, 0.047 * vmax)],
    );
    s.headroom(0.45);
    // the runs per speed as a note: labels over the points ran into each other and the legend
    s.note(
        format!(
            "runs per speed:\n{}",
            summary
                .speeds
                .chunks(4)
                .map(|c| c
                    .iter()
                    .map(|r| format!("{:.0} cm/s: {}", r.v0_cm_per_s, r.runs))
                    .collect::<Vec<_>>()
                    .join(", "))
                .collect::<Vec<_>>()
                .join("\n")
        ),
        false,
    );
    s
}

/// One reading of F*: its points with error bars and, where it fits, its weighted line.
fn add_reading(
    s: &mut Panel,
    summary: &ReproduceSummary,
    name: &str,
    colour: usize,
    read: Reading,
) {
    let (pts, errs): (Vec<(f64, f64)>, Vec<f64>) = summary
        .speeds
        .iter()
        .filter_map(|r| match read(r) {
            (Some(f), e) => Some(((r.v0_cm_per_s, f), e.unwrap_or(f64::NAN))),
            _ => None,
        })
        .unzip();
    let (xs, ys): (Vec<f64>, Vec<f64>) = pts.iter().copied().unzip();
    let fit = weighted_line_fit(&xs, &ys, &errs);
    s.curve(
        match fit {
            Some((f, _)) => format!(
                "{name}: slope {:.3} ± {:.3} (SE) mN s/cm",
                f.slope, f.slope_err
            ),
            None => name.to_string(),
        },
        colour,
        CurveStyle::ErrorBars(errs),
        pts,
    );
    if let Some((f, _)) = fit {
        let (a, b) = (
            xs.iter().copied().fold(f64::MAX, f64::min),
            xs.iter().copied().fold(f64::MIN, f64::max),
        );
        s.curve(
            "",
            colour,
            CurveStyle::Dashed,
            vec![
                (a, f.intercept + f.slope * a),
                (b, f.intercept + f.slope * b),
            ],
        );
    }
}
