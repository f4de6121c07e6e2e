//! The reproduction's README: the P1–P9 table, α both ways, the variant study, the bed, and
//! the figure list, as Markdown.

use std::fmt::Write as _;

use dem_scenarios::reproduce::table::ReproduceSummary;

/// The two-sided Student-t quantile for a family-wise 5 % over `m` comparisons (Bonferroni)
/// of paired means over `pairs` pairs: t with P(|T| > t) = 0.05/m at `pairs` − 1 dof (the
/// normal quantile would understate it: 2.50 against t₁₉'s 2.76 for four comparisons).
fn bonferroni_t(m: usize, pairs: usize) -> f64 {
    dem_scenarios::reproduce::equivalence::student_t_quantile(
        1.0 - 0.025 / m as f64,
        pairs.saturating_sub(1) as f64,
    )
}

/// A relative change and its error as "+1.2 ± 0.3 %" ("n/a" without a value, no "±" without
/// an error).
fn percent_pm(x: f64, err: f64) -> String {
    match (x.is_finite(), err.is_finite()) {
        (false, _) => "n/a".into(),
        (true, false) => format!("{:+.1} %", 100.0 * x),
        (true, true) => format!("{:+.1} ± {:.1} %", 100.0 * x, 100.0 * err),
    }
}

fn num(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() => {
            if v != 0.0 && (v.abs() < 1e-2 || v.abs() >= 1e4) {
                format!("{v:.3e}")
            } else {
                format!("{v:.4}")
            }
        }
        _ => "n/a".into(),
    }
}

/// The P1–P9 table as Markdown.
pub fn table(s: &ReproduceSummary) -> String {
    let mut t = String::from(
        "| id | observable | PC04 | ours | uncertainty | band | pass | note |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in &s.rows {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {}{} | {} | {}–{} | {} | {} |",
            r.id,
            r.observable,
            r.pc04_text,
            num(r.ours),
            // "1": dimensionless, no unit to print
            if r.unit == "1" {
                String::new()
            } else {
                format!(" {}", r.unit)
            },
            num(r.uncertainty),
            r.band[0],
            r.band[1],
            if r.pass { "pass" } else { "**fail**" },
            r.note
        );
    }
    t
}

/// The whole README of a campaign folder; `figures` are the stems of the figures written.
pub fn readme(s: &ReproduceSummary, figures: &[String]) -> String {
    let mut t = String::new();
    header(&mut t, s);
    t.push_str("## P1–P9 (physics §6; P9: docs/constant_deceleration_margins.md)\n\n");
    t.push_str(&table(s));
    alpha_section(&mut t, s);
    variants_section(&mut t, s);
    elasticities_section(&mut t, s);
    per_speed_section(&mut t, s);
    bed_section(&mut t, s);
    t.push_str("\n## Figures\n\n");
    for f in figures {
        let _ = writeln!(t, "- [`{f}.png`]({f}.png) ([SVG]({f}.svg))");
    }
    provenance_section(&mut t, s);
    t
}

/// What quick mode's numbers are good for.
const QUICK_NOTE: &str =
    "Quick mode runs the pipeline on a 30 × 34 d₁ bed with 2 runs per speed: its numbers \
     test the pipeline, not the physics, and most rows fail for want of an ensemble.\n\n";

/// The title, the members done, how the campaign was made, its law and wall time.
fn header(t: &mut String, s: &ReproduceSummary) {
    let _ = writeln!(
        t,
        "# PC04 reproduction ({} mode)\n\n{} of {} members done{}. Made by: `{}`.\n",
        s.mode,
        s.members_done,
        s.members_planned,
        if s.missing.is_empty() {
            String::new()
        } else {
            format!(" (missing: {})", s.missing.join(", "))
        },
        s.provenance.commands.join("`, `")
    );
    let p = &s.provenance;
    if let Some(law) = &p.law {
        let _ = writeln!(
            t,
            "**Contact law: {law}, not PC04's** (`--law`): the table scores this law's runs against PC04's numbers; PC04's own variants (two-sided damping, the spring-settled bed) are not in this campaign.\n"
        );
    }
    if !p.runs.is_empty() {
        let _ = writeln!(
            t,
            "Wall time: {:.0} s over {} local run(s) of `dem reproduce` on {} ({}){}; the members' drops alone: {:.0} s summed over their processes.\n",
            p.runs_wall_time_s,
            p.runs.len(),
            p.machine,
            p.cpu_model,
            p.beds_wall_time_s.map_or(String::new(), |b| format!(
                "; the beds' preparations (`dem bed`, reports in beds/) took {b:.0} s summed over their processes"
            )),
            p.members_wall_time_s
        );
    }
    if s.mode == dem_scenarios::reproduce::plan::QUICK_MODE {
        t.push_str(QUICK_NOTE);
    }
}

/// Which reading of α is PC04's.
const ALPHA_NOTE: &str =
    "\nErrors are SEs. Only the first row is PC04's α (the slope of the penetration-window \
     deceleration against v₀, Fig. 2(b)'s inset). The whole-stop reading is a stopping-time \
     scale: it is not proportional to v₀ (see v₀/(g t_stop) per speed below) and it moves \
     with the stop threshold.\n";

/// α from the penetration window and from the whole stop (and with a free intercept).
fn alpha_section(t: &mut String, s: &ReproduceSummary) {
    let a = &s.alpha;
    let _ = writeln!(
        t,
        "\n## α two ways (s/cm; PC04 {:.4})\n\n| definition | α | error |\n|---|---|---|\n\
         | penetration-window parabola, through the origin | {} | {} |\n\
         | whole stop v₀/(g t_stop), through the origin | {} | {} |",
        a.pc04_s_per_cm,
        num(Some(a.penetration_window_s_per_cm)),
        num(Some(a.penetration_window_s_per_cm_err)),
        num(Some(a.whole_stop_s_per_cm)),
        num(Some(a.whole_stop_s_per_cm_err)),
    );
    if let Some(f) = a.penetration_window_free_intercept {
        let _ = writeln!(
            t,
            "| penetration window, free intercept: A/g = {:.3} (± {:.3}) + α v₀ | {} | {} |",
            f.intercept,
            f.intercept_err,
            num(Some(f.slope)),
            num(Some(f.slope_err))
        );
    }
    t.push_str(ALPHA_NOTE);
}

/// The variants at 238 cm/s against the baseline, with the Bonferroni threshold.
fn variants_section(t: &mut String, s: &ReproduceSummary) {
    t.push_str(
        "\n## Variants at 238 cm/s\n\n| variant | what changes | runs | bed φ | α = (A/g)/v₀ (s/cm) | ± SE | vs baseline (ensemble means) | vs baseline, paired by bed, ± SE (pairs) | z_f vs baseline, paired, ± SE |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for v in &s.variants {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {:+.1} % | {} ({}) | {} |",
            v.name,
            v.description,
            v.runs,
            num(Some(v.bed_area_fraction.mean)),
            num(Some(v.alpha_s_per_cm)),
            num(Some(v.alpha_err)),
            100.0 * v.change_vs_baseline,
            percent_pm(v.paired_change_vs_baseline, v.paired_change_err),
            v.paired_runs,
            percent_pm(v.paired_depth_change_vs_baseline, v.paired_depth_change_err)
        );
    }
    let compared: Vec<_> = s.variants.iter().filter(|v| v.name != "baseline").collect();
    let fewest = compared.iter().map(|v| v.paired_runs).min().unwrap_or(0);
    if compared.len() > 1 && fewest >= 2 {
        let _ = writeln!(
            t,
            "\n{} variants are compared with the baseline: for a family-wise 5 % a single paired change needs |change| > {:.2} SE (Bonferroni, two-sided, Student t at {} dof: the fewest pairs, {fewest}, less one).",
            compared.len(),
            bonferroni_t(compared.len(), fewest),
            fewest - 1
        );
    }
}

/// α's elasticities from the variants' paired changes, if any.
fn elasticities_section(t: &mut String, s: &ReproduceSummary) {
    if !s.elasticities.is_empty() {
        t.push_str(
            "\n## Elasticities of α at 238 cm/s (from the variants' paired changes; ± SE)\n\n| variant | parameter | relative change | Δα/α | d ln α / d ln p | resolved (> 2 SE) | change that would reach PC04's α at this elasticity |\n|---|---|---|---|---|---|---|\n",
        );
        for e in &s.elasticities {
            let _ = writeln!(
                t,
                "| {} | {} | {:+.2} % | {} | {:.3} ± {:.3} | {} | {} |",
                e.variant,
                e.parameter,
                100.0 * e.relative_change,
                percent_pm(e.alpha_change, e.alpha_change_err),
                e.elasticity,
                e.elasticity_err,
                if e.resolved { "yes" } else { "no" },
                if e.change_for_pc04.is_finite() {
                    format!("{:+.0} %", 100.0 * e.change_for_pc04)
                } else {
                    "beyond a factor 2".into()
                }
            );
        }
    }
}

/// The baseline's numbers per speed, with the Katsuragi–Durian spread.
fn per_speed_section(t: &mut String, s: &ReproduceSummary) {
    t.push_str(
        "\n## Per speed (baseline)\n\n| v₀ (cm/s) | runs | A/g (parabola) | A/g (line to v) | v₀/(g t_stop) | t_stop (s) | z_f (cm) | F* likelihood (mN) | F* breakpoint (mN) | F* inflection (mN) | tail scale (mN) | KD d (cm) | KD κ (N/m) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let pm = |st: dem_scenarios::reproduce::ensemble::Stat, scale: f64| {
        if st.std.is_finite() {
            format!("{:.3} ± {:.3}", st.mean * scale, st.std * scale)
        } else {
            format!("{:.3}", st.mean * scale)
        }
    };
    // a reading with its bootstrap SD over the runs
    let with_err = |v: Option<f64>, e: Option<f64>| match (v, e) {
        (Some(f), Some(e)) => format!("{f:.1} ± {e:.1}"),
        (f, _) => num(f),
    };
    for r in &s.speeds {
        let kd = r.katsuragi_durian;
        let _ = writeln!(
            t,
            "| {:.0} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.v0_cm_per_s,
            r.runs,
            pm(r.accel_over_g, 1.0),
            pm(r.accel_over_g_linear, 1.0),
            pm(r.mean_accel_over_g, 1.0),
            pm(r.t_stop_s, 1.0),
            pm(r.depth_final_m, 100.0),
            with_err(r.f_star_likelihood_mn, r.f_star_likelihood_err_mn),
            with_err(r.f_star_mn, r.f_star_err_mn),
            with_err(r.f_star_inflection_mn, r.f_star_inflection_err_mn),
            with_err(r.tail_scale_mn, r.tail_scale_err_mn),
            num(kd.map(|k| 100.0 * k.drag_length_m)),
            num(kd.map(|k| k.kappa_n_per_m)),
        );
    }
    let _ = writeln!(
        t,
        "\nA/g … z_f: mean ± SD over the runs. F* and the tail scale above the likelihood F*: \
         value ± bootstrap SD over the runs (P7 reads the likelihood F*), over the resamples in \
         which F* was found: {}. \
         Katsuragi–Durian fit M dv/dt = Mg − M v²/d − κz to each ensemble-mean trajectory \
         (0.02 s to min(0.15 s, t_stop − 5 ms)); relative spread over the speeds: d {:.0} %, κ {:.0} %.",
        failed_resamples(s),
        100.0 * s.katsuragi_durian_spread[0],
        100.0 * s.katsuragi_durian_spread[1]
    );
}

/// Per speed, how many bootstrap resamples found no F* (likelihood / breakpoint /
/// inflection), or "none failed".
fn failed_resamples(s: &ReproduceSummary) -> String {
    let n = dem_scenarios::reproduce::ensemble::F_STAR_RESAMPLES;
    let with: Vec<String> = s
        .speeds
        .iter()
        .filter(|r| r.f_star_resamples_failed.iter().any(|&k| k > 0))
        .map(|r| {
            let [l, b, i] = r.f_star_resamples_failed;
            format!("{:.0} cm/s {l} / {b} / {i}", r.v0_cm_per_s)
        })
        .collect();
    if with.is_empty() {
        format!("none of the {n} resamples failed at any speed")
    } else {
        format!(
            "of {n} resamples, failed (likelihood / breakpoint / inflection) at {}; elsewhere none",
            with.join(", ")
        )
    }
}

/// The baseline beds against PC04's.
fn bed_section(t: &mut String, s: &ReproduceSummary) {
    let b = &s.bed;
    let _ = writeln!(
        t,
        "\n## The bed\n\n| | ours (baseline beds) | PC04 |\n|---|---|---|\n| grains | {} | 15 000 |\n\
         | height (half-bulk) | {:.1} ± {:.1} d₁ | {} d₁ |\n| bulk area fraction | {:.3} ± {:.3} | {} |",
        b.grains,
        b.height_d1.mean,
        if b.height_d1.std.is_finite() { b.height_d1.std } else { 0.0 },
        b.pc04_height_d1,
        b.area_fraction_bulk.mean,
        if b.area_fraction_bulk.std.is_finite() { b.area_fraction_bulk.std } else { 0.0 },
        b.pc04_area_fraction
    );
}

/// Version, date, machine and the drops' step.
fn provenance_section(t: &mut String, s: &ReproduceSummary) {
    let p = &s.provenance;
    let _ = writeln!(
        t,
        "\n## Provenance\n\nversion {}, collected {} on {}; members' drop wall time {:.0} s in all.",
        p.version, p.date, p.machine, p.members_wall_time_s
    );
    match (&p.preset, p.step) {
        (Some(pr), _) => {
            let _ = writeln!(
                t,
                "Drops at the step preset '{}': dt = {} us, {:?} integrator ({}; {}).",
                pr.name,
                pr.dt_s * 1e6,
                pr.integrator,
                pr.status,
                pr.evidence
            );
        }
        (None, Some((dt, i))) => {
            let _ = writeln!(t, "Drops at dt = {} us, {i:?} integrator.", dt * 1e6);
        }
        (None, None) => {}
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn bonferroni_quantiles_match_tables() {
        // two-sided Student t at a family-wise 5 %, from mpmath's inverse of the regularised
        // incomplete beta: 2.093 for one comparison of 20 pairs, 2.759 for four (the normal
        // law would give 2.498), 4.315 for four of 5 pairs, 2.940 for ten of 50
        for (m, pairs, t) in [
            (1, 20, 2.093),
            (4, 20, 2.759),
            (4, 5, 4.315),
            (10, 50, 2.940),
        ] {
            let q = super::bonferroni_t(m, pairs);
            assert!((q - t).abs() < 2e-3, "{m} of {pairs}: {q}");
        }
    }
}
