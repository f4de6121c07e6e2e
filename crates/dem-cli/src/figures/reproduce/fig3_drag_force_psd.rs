//! Fig. 3: the drag force F_y(t) of one run at 238 cm/s, and the ensemble's power spectrum
//! with its exponent (and how that moves with the fit range).

use dem_scenarios::reproduce::ensemble::{Group, Stat};
use dem_scenarios::reproduce::member::MemberResult;
use dem_scenarios::reproduce::plan::{Variant, V238};

use super::select::{baseline, figure_run};
use crate::figures::panel::{plus_minus, CurveStyle, Panel, Rule};

/// The two panels: the force trace and its spectrum.
pub fn panels(all: &[Group], results: &[MemberResult]) -> Vec<Panel> {
    vec![force_panel(results), spectrum_panel(all, results)]
}

/// The samples of a long trace reduced to the minimum and maximum of each of `columns`
/// equal time bins, in time order (min then max): drawn as one line, the trace's envelope
/// without the aliasing of 25 000 samples drawn into a few hundred pixels.
fn min_max_envelope(t: &[f64], y: &[f64], columns: usize) -> Vec<(f64, f64)> {
    let (Some(&t0), Some(&t1)) = (t.first(), t.last()) else {
        return Vec::new();
    };
    let width = (t1 - t0) / columns.max(1) as f64;
    let mut out = Vec::with_capacity(2 * columns);
    let mut k = 0;
    while k < t.len() {
        let col = (((t[k] - t0) / width) as usize).min(columns - 1);
        let (mut lo, mut hi) = (y[k], y[k]);
        let mut j = k + 1;
        while j < t.len() && (((t[j] - t0) / width) as usize).min(columns - 1) == col {
            lo = lo.min(y[j]);
            hi = hi.max(y[j]);
            j += 1;
        }
        let tc = t0 + (col as f64 + 0.5) * width;
        out.push((tc, lo));
        out.push((tc, hi));
        k = j;
    }
    out
}

/// F_y(t) of the 238 cm/s figure run, as its envelope, with the regimes marked.
fn force_panel(results: &[MemberResult]) -> Panel {
    let mut f = Panel::new(
        "F_y(t) on the projectile, one run at 238 cm/s (envelope: min and max per 0.25 ms)",
        "t (s)",
        "F_y (N)",
    );
    if let Some(fig) = figure_run(results, V238).and_then(|r| r.figure.as_ref()) {
        // the record's own interval (10 µs at PC04's step; one step at a coarser one)
        let dt_us = fig
            .force_t_s
            .windows(2)
            .next()
            .map_or(f64::NAN, |w| 1e6 * (w[1] - w[0]));
        f.curve(
            format!("samples every {dt_us:.0} us"),
            0,
            CurveStyle::Thin,
            min_max_envelope(&fig.force_t_s, &fig.force_y_n, 1000),
        );
    }
    f.rules = vec![
        Rule::mark(0.0, "impact"),
        Rule::mark(0.02, "penetration"),
        Rule::mark(0.15, "collapse"),
    ];
    f
}

/// The ensemble-mean spectrum at 238 cm/s in logs, the least-squares line to it on the fit
/// band, the per-run exponents' mean in the legend, and a note of the exponent on every fit
/// range.
fn spectrum_panel(all: &[Group], results: &[MemberResult]) -> Panel {
    let mut s = Panel::new(
        "PSD of F_y, 0.02-0.15 s, ensemble mean at 238 cm/s",
        "log10 f (Hz)",
        "log10 PSD (N^2/Hz)",
    );
    let Some(g) = baseline(all, V238) else {
        return s;
    };
    let [fr, p] = &g.mean_spectrum;
    let pts: Vec<(f64, f64)> = fr
        .iter()
        .zip(p)
        .filter(|(a, b)| **a > 0.0 && **b > 0.0)
        .map(|(a, b)| (a.log10(), b.log10()))
        .collect();
    // the least-squares line to this mean spectrum's log-log points in the band (the per-run
    // exponents' mean, P4's reading, is said in the legend, not drawn: it is not a fit to
    // this spectrum, which is curved)
    let band: Vec<(f64, f64)> = pts
        .iter()
        .copied()
        .filter(|(x, _)| *x >= 50f64.log10() && *x <= 2000f64.log10())
        .collect();
    s.curve(format!("{} runs", g.runs), 0, CurveStyle::Solid, pts);
    let xs: Vec<f64> = band.iter().map(|q| q.0).collect();
    let ys: Vec<f64> = band.iter().map(|q| q.1).collect();
    if let Some(fit) = dem_scenarios::stats::line_fit(&xs, &ys) {
        let (a, b) = (50f64.log10(), 2000f64.log10());
        s.curve(
            format!(
                "least squares to this mean spectrum, 50 Hz - 2 kHz: f^{:.2}",
                fit.slope
            ),
            1,
            CurveStyle::Dashed,
            vec![
                (a, fit.intercept + fit.slope * a),
                (b, fit.intercept + fit.slope * b),
            ],
        );
    }
    let p4 = format!(
        "P4: the per-run exponents' mean {:.2}{} (SD); PC04 2.1 ± 0.2",
        g.psd_exponent.mean,
        plus_minus(g.psd_exponent.std, 2)
    );
    match fit_range_note(results) {
        Some(note) => s.note(format!("{p4}\n{note}"), true),
        None => s.note(p4, true),
    }
    s
}

/// How the exponent moves with the fit range: the mean over the 238 cm/s baseline runs of
/// the exponent on every range each member was fitted on (none without ranges).
fn fit_range_note(results: &[MemberResult]) -> Option<String> {
    let runs: Vec<&MemberResult> = results
        .iter()
        .filter(|r| r.member.variant == Variant::Baseline && r.member.v0_m_per_s == V238)
        .collect();
    let ranges = runs.first().map_or(0, |r| r.summary.psd_fits.len());
    let lines: Vec<String> = (0..ranges)
        .map(|j| {
            let e = Stat::of(
                runs.iter()
                    .filter_map(|r| r.summary.psd_fits.get(j).map(|f| f.exponent)),
            );
            let (lo, hi) = runs[0]
                .summary
                .psd_fits
                .get(j)
                .map_or((f64::NAN, f64::NAN), |f| (f.f_min_hz, f.f_max_hz));
            format!(
                "fit {lo:.0}-{hi:.0} Hz: exponent {:.2} ± {:.2} (SD, {} runs)",
                e.mean, e.std, e.n
            )
        })
        .collect();
    (!lines.is_empty()).then(|| {
        format!(
            "the exponent's dependence on the fit range:\n{}",
            lines.join("\n")
        )
    })
}
