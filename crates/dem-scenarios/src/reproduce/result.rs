//! The result of one member (`members/ID.json`, `.json.gz` for the figure run): only what the
//! collection needs, so that the results of a whole campaign stay small.

use serde::{Deserialize, Serialize};

use crate::analysis::psd::Spectrum;
use crate::drop::{ForcePicture, ProjectileContact};
use crate::drop_summary::DropSummary;
use crate::reproduce::plan::Member;

/// Cadence of the kept trajectories (block averages of the 10 µs record), s.
pub const COARSE_INTERVAL_S: f64 = 5e-4;
/// Highest kept frequency of a member's force spectrum, Hz.
pub const SPECTRUM_MAX_HZ: f64 = 5_000.0;

/// The trajectory at [`COARSE_INTERVAL_S`]: bin k averages the samples with
/// t in [k Δ, (k+1) Δ).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CoarseSeries {
    /// Bin centres, s after first contact.
    pub t_s: Vec<f64>,
    /// Depth below the surface, m.
    pub depth_m: Vec<f64>,
    /// Downward speed, m/s.
    pub velocity_m_per_s: Vec<f64>,
    /// Grain force on the projectile, y component, N.
    pub force_y_n: Vec<f64>,
}

/// Counts of grain–grain normal forces in the P(F) region, pooled around one time, in bins of
/// [`BIN_MN`](crate::analysis::force_pdf::BIN_MN) from 0 ([physics §5.4](dem_core::physics)), so
/// that members add up exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForceCounts {
    /// Target time, s.
    pub t_s: f64,
    /// `counts[k]`: forces in [k, k+1) × 0.5 mN.
    pub counts: Vec<u64>,
}

/// Bed measurements a member saw ([physics §6, I1](dem_core::physics); PC04 states H = 65 d₁,
/// φ = 0.81).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BedNumbers {
    /// Height (half-bulk definition), d₁.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub height_over_d1: f64,
    /// Bulk area fraction.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub area_fraction_bulk: f64,
    /// Grains.
    pub grains: usize,
}

/// What one figure run keeps beyond the ensemble numbers.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FigureData {
    /// F_y at the record's full cadence (10 µs), t in s after first contact (Fig. 3).
    pub force_t_s: Vec<f64>,
    /// F_y, N.
    pub force_y_n: Vec<f64>,
    /// Every projectile contact in the Fig. 4 window.
    pub contacts: Vec<ProjectileContact>,
    /// Force-chain pictures (Fig. 1), cropped to ±3 D around the impact abscissa.
    pub pictures: Vec<ForcePicture>,
}

/// The result of one member, written atomically to `DIR/members/ID.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MemberResult {
    /// The member as planned.
    pub member: Member,
    /// The drop's summary (kinematics, PSD fits, Fig. 4/5 numbers; its wall time and thread
    /// count are provenance, never used in the table).
    pub summary: DropSummary,
    /// The bed it dropped on.
    pub bed: BedNumbers,
    /// Trajectory at 0.5 ms.
    pub series: CoarseSeries,
    /// Welch PSD of F_y over the penetration window, up to 5 kHz.
    pub spectrum: Option<Spectrum>,
    /// P(F) counts at each of the drop's P(F) times.
    pub force_counts: Vec<ForceCounts>,
    /// Only for the member marked `figure_run`.
    pub figure: Option<FigureData>,
}

/// Ok if every `(name, length)` of `arrays` has the first one's length, else the message
/// naming the two fields that differ.
fn same_lengths(arrays: &[(&str, usize)]) -> Result<(), String> {
    let Some(&(first, n)) = arrays.first() else {
        return Ok(());
    };
    match arrays.iter().find(|&&(_, m)| m != n) {
        Some(&(name, m)) => Err(format!(
            "{name} holds {m} values but {first} holds {n} (they must have one length)"
        )),
        None => Ok(()),
    }
}

/// Most P(F) bins a member may hold: 20 000 bins of
/// [`BIN_MN`](crate::analysis::force_pdf::BIN_MN) are contact forces up to 10 N, seven times
/// the largest of the committed campaigns (2 754 bins, 1.4 N at 400 cm/s). The breakpoint and
/// likelihood analyses are quadratic in the populated bins: a member file with far more
/// (200 000) would keep `collect` busy for ever, so it is refused by name instead.
pub const MAX_FORCE_BINS: usize = 20_000;

impl MemberResult {
    /// Ok if the arrays that go together have one length (the series' four columns, the
    /// spectrum's frequencies and powers, the figure run's F_y record and each picture's
    /// columns) and no P(F) holds more than [`MAX_FORCE_BINS`] bins, else the message naming
    /// the field.
    pub fn check_lengths(&self) -> Result<(), String> {
        if let Some((k, c)) = self
            .force_counts
            .iter()
            .enumerate()
            .find(|(_, c)| c.counts.len() > MAX_FORCE_BINS)
        {
            return Err(format!(
                "force_counts[{k}].counts holds {} bins (t = {} s); at most {MAX_FORCE_BINS} \
                 (contact forces up to 10 N) are analysed",
                c.counts.len(),
                c.t_s
            ));
        }
        let s = &self.series;
        same_lengths(&[
            ("series.t_s", s.t_s.len()),
            ("series.depth_m", s.depth_m.len()),
            ("series.velocity_m_per_s", s.velocity_m_per_s.len()),
            ("series.force_y_n", s.force_y_n.len()),
        ])?;
        if let Some(sp) = &self.spectrum {
            same_lengths(&[
                ("spectrum.frequency_hz", sp.frequency_hz.len()),
                ("spectrum.power", sp.power.len()),
            ])?;
        }
        let Some(fig) = &self.figure else {
            return Ok(());
        };
        same_lengths(&[
            ("figure.force_t_s", fig.force_t_s.len()),
            ("figure.force_y_n", fig.force_y_n.len()),
        ])?;
        fig.pictures.iter().enumerate().try_for_each(|(k, p)| {
            same_lengths(&[
                ("x_m", p.x_m.len()),
                ("y_m", p.y_m.len()),
                ("radius_m", p.radius_m.len()),
                ("species", p.species.len()),
                ("force_sum_n", p.force_sum_n.len()),
            ])
            .map_err(|e| format!("figure.pictures[{k}].{e}"))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::synthetic::{member, with_counts};
    use crate::reproduce::variant::Variant;

    /// A member with 200 000 P(F) bins (it kept `collect` busy for ever) is refused naming
    /// the field; the largest committed size and the bound itself pass.
    #[test]
    fn a_force_pdf_beyond_the_bound_is_refused_by_name() {
        let r = member(Variant::Baseline, 1.12, 1, 0.0, 1e-6);
        for (bins, ok) in [(2_754, true), (MAX_FORCE_BINS, true), (200_000, false)] {
            let counts = vec![vec![1u64; bins]];
            let m = with_counts(r.clone(), &[0.02], &counts);
            match m.check_lengths() {
                Ok(()) => assert!(ok, "{bins} bins accepted"),
                Err(e) => {
                    assert!(!ok, "{bins} bins refused: {e}");
                    assert!(
                        e.contains("force_counts[0].counts holds 200000 bins"),
                        "{e}"
                    );
                }
            }
        }
    }
}
