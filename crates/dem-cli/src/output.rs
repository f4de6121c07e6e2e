//! The data files a drop writes into its output folder (CSV time series, spectrum, JSON
//! summary), their fixed names, and the analysis computed once and handed to every writer.
//! The figures are in [`crate::figures::drop`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use dem_core::law::ContactLaw;
use dem_scenarios::analysis::psd::Spectrum;
use dem_scenarios::drop::{
    DropRun, FORCE_SAMPLE_CSV_HEADER, PROJECTILE_CONTACT_CSV_HEADER, SAMPLE_CSV_HEADER,
};
use dem_scenarios::drop_summary::{force_spectrum, summarize_with_spectrum, DropSummary};

/// Time series of the projectile, one row per sample.
pub const TIMESERIES_CSV: &str = "timeseries.csv";
/// Per-grain forces on the projectile (PC04 Fig. 4 data).
pub const PROJECTILE_CONTACTS_CSV: &str = "projectile_contacts.csv";
/// Normal forces in the half-disk below the projectile at the sampling times (Fig. 5 data).
pub const FORCE_SAMPLES_CSV: &str = "force_samples.csv";
/// Welch spectrum of F_y over the penetration window (Fig. 3 inset data).
pub const PSD_CSV: &str = "psd.csv";
/// The run's summary.
pub const SUMMARY_JSON: &str = "summary.json";
/// The list of exactly this run's files.
pub const MANIFEST_JSON: &str = "manifest.json";
/// z(t) with its parabola fit.
pub const DEPTH_PNG: &str = "depth.png";
/// v(t) with its linear fit.
pub const VELOCITY_PNG: &str = "velocity.png";
/// F_y(t) (PC04 Fig. 3).
pub const FORCE_PNG: &str = "force.png";
/// The force spectrum with its power-law fit (PC04 Fig. 3 inset).
pub const PSD_PNG: &str = "psd.png";
/// Per-grain y forces on the projectile (PC04 Fig. 4).
pub const CONTACTS_PNG: &str = "fig4_contacts.png";
/// P(F) at the sampling times (PC04 Fig. 5).
pub const FORCE_PDF_PNG: &str = "force_pdf.png";

/// Every fixed name `dem drop` may write into its folder (besides `forces_t*.png` and `vtk/`).
pub const DROP_OUTPUTS: [&str; 12] = [
    TIMESERIES_CSV,
    PROJECTILE_CONTACTS_CSV,
    FORCE_SAMPLES_CSV,
    PSD_CSV,
    SUMMARY_JSON,
    MANIFEST_JSON,
    DEPTH_PNG,
    VELOCITY_PNG,
    FORCE_PNG,
    PSD_PNG,
    CONTACTS_PNG,
    FORCE_PDF_PNG,
];

/// What every writer of a drop's outputs reads: the summary and the force spectrum, each
/// computed once.
pub struct DropAnalysis {
    /// The run's summary (with its status line).
    pub summary: DropSummary,
    /// Welch spectrum of F_y over the penetration window, if the record covers it.
    pub spectrum: Option<Spectrum>,
}

impl DropAnalysis {
    /// Analyses `run` once.
    pub fn new<L: ContactLaw>(run: &DropRun<L>, status: &str) -> Self {
        let spectrum = force_spectrum(run);
        let summary = summarize_with_spectrum(run, status, spectrum.as_ref());
        Self { summary, spectrum }
    }
}

fn write(path: &Path, text: &str) -> Result<()> {
    dem_scenarios::files::write_atomic(path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

/// Writes the CSV outputs (cheap, always done first so a plotting failure loses nothing;
/// `summary.json` follows the figures, see [`write_summary`]). Returns the files written.
pub fn write_data<L: ContactLaw>(
    dir: &Path,
    run: &DropRun<L>,
    analysis: &DropAnalysis,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let rec = run.record();
    let mut files = Vec::new();
    let mut s = format!("{SAMPLE_CSV_HEADER}\n");
    for r in &rec.samples {
        let _ = writeln!(s, "{}", r.csv_row());
    }
    files.push(dir.join(TIMESERIES_CSV));
    write(files.last().expect("pushed"), &s)?;
    let mut s = format!("{PROJECTILE_CONTACT_CSV_HEADER}\n");
    for c in &rec.projectile_contacts {
        let _ = writeln!(s, "{}", c.csv_row());
    }
    files.push(dir.join(PROJECTILE_CONTACTS_CSV));
    write(files.last().expect("pushed"), &s)?;
    let mut s = format!("{FORCE_SAMPLE_CSV_HEADER}\n");
    for f in &rec.force_samples {
        for row in f.csv_rows() {
            let _ = writeln!(s, "{row}");
        }
    }
    files.push(dir.join(FORCE_SAMPLES_CSV));
    write(files.last().expect("pushed"), &s)?;
    if let Some(spec) = &analysis.spectrum {
        let mut s = String::from("frequency_hz,psd_n2_per_hz\n");
        for (f, p) in spec.frequency_hz.iter().zip(&spec.power) {
            let _ = writeln!(s, "{f:.6e},{p:.6e}");
        }
        files.push(dir.join(PSD_CSV));
        write(files.last().expect("pushed"), &s)?;
    }
    Ok(files)
}

/// Writes `summary.json` (the run's numbers and its status) and returns its path. Written
/// after the figures, so that its status can say when they were not written.
pub fn write_summary(dir: &Path, summary: &DropSummary) -> Result<PathBuf> {
    let path = dir.join(SUMMARY_JSON);
    write(&path, &serde_json::to_string_pretty(summary)?)?;
    Ok(path)
}

/// The run's status once its figures are written or not: `status` itself, or `status`
/// followed by the figure error (the data files are written; the figures are not all there).
pub fn status_with_figures(status: &str, figures: &Result<Vec<PathBuf>>) -> String {
    match figures {
        Ok(_) => status.to_string(),
        Err(e) => format!("{status}; figures not written: {e:#}"),
    }
}
