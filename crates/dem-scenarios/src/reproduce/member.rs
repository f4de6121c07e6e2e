//! One ensemble member: prepare (or reuse) its bed, drop, and keep the compact result the
//! collection needs ([`MemberResult`]).

use std::io::Write as _;

use crate::analysis::force_pdf::force_counts;
use crate::analysis::psd::Spectrum;
use crate::bed_file::{load_any_bed, load_bed, LoadedBed};
use crate::bed_metrics::bed_metrics;
use crate::drop::{DropConfig, DropRun, ForcePicture};
use crate::drop_summary::{force_spectrum, summarize_with_spectrum};
use crate::error::ScenarioError;
use crate::grains::{DiskKind, PROJECTILE, SMALL_GRAIN};
use crate::law_file::LawSpec;
use crate::progress::ProgressSink;
use crate::reproduce::drop_law::DropLaw;
use crate::reproduce::knob::{Knob, STIFFNESS_RELAX_S};
use crate::reproduce::plan::Member;
use dem_core::law::ContactLaw;
use dem_core::particles::Particles;

pub use crate::reproduce::campaign_dir::CampaignDir;
pub use crate::reproduce::cluster_files::{host_name, write_atomic, LockOwner};
pub use crate::reproduce::result::{
    BedNumbers, CoarseSeries, FigureData, ForceCounts, MemberResult, COARSE_INTERVAL_S,
    SPECTRUM_MAX_HZ,
};

/// Loads the member's bed from `DIR/beds/KEY.snap`, preparing and saving it first if no
/// other member has (the preparation is seeded, so every preparer writes the same bytes).
/// The bed is always the one read back from the file.
pub fn member_bed(
    dir: &CampaignDir,
    member: &Member,
    progress: &mut dyn ProgressSink,
) -> Result<dem_core::world::World<dem_core::law::Pc04Law>, ScenarioError> {
    let path = dir.bed_file(member)?;
    let config = member.bed.config();
    if path.exists() {
        // a bed file that reads is used only if it is the planned bed (one that does not
        // read, e.g. cut short, is prepared again)
        match load_any_bed(&path, None) {
            Ok((LoadedBed::Pc04(world), _)) => {
                planned_bed(&path, &config, world.particles(), world.walls())?;
                if *world.law() != config.law {
                    return Err(not_planned(
                        &path,
                        format!(
                            "its law ({:?}) is not the planned bed's ({:?})",
                            world.law(),
                            config.law
                        ),
                    ));
                }
                return Ok(world);
            }
            Ok((other, _)) => {
                return Err(not_planned(
                    &path,
                    format!(
                        "it was prepared under {}, the plan's bed under PC04's law",
                        other.law_name()
                    ),
                ))
            }
            Err(_) => {}
        }
    }
    config.validate()?;
    let world = config.prepare(progress)?;
    write_atomic(&path, &world.snapshot().to_bytes()?)?;
    // every member starts from the saved bed, also the one that prepared it (counters such
    // as the list rebuilds are not part of a snapshot)
    Ok(load_bed(&path, None)?.0)
}

/// The error for a bed file that is not the plan's bed.
fn not_planned(path: &std::path::Path, why: String) -> ScenarioError {
    ScenarioError::Parse {
        path: path.display().to_string(),
        line: 0,
        reason: format!(
            "not the planned bed ({why}): a file of another bed saved under this name; remove it to prepare the planned one"
        ),
    }
}

/// Refuses a bed of another size than `config` plans: another number of grains or another
/// box width (the distance between its side walls).
fn planned_bed<L>(
    path: &std::path::Path,
    config: &crate::bed::BedConfig<L>,
    particles: &Particles,
    walls: &[dem_core::walls::Wall],
) -> Result<(), ScenarioError> {
    let planned = config.n_small + config.n_large;
    if particles.len() != planned {
        return Err(not_planned(
            path,
            format!("{} grains, the plan's bed has {planned}", particles.len()),
        ));
    }
    let side = |sign: f64| {
        walls
            .iter()
            .filter(|w| w.normal.x * sign > 0.5)
            .map(|w| w.point.x)
            .next()
    };
    let width = side(-1.0).zip(side(1.0)).map(|(right, left)| right - left);
    if !width.is_some_and(|w| (w - config.width_m).abs() <= 1e-9 * config.width_m) {
        return Err(not_planned(
            path,
            format!(
                "a box {} m wide, the plan's bed is {} m wide",
                width.map_or("of unknown width".into(), |w| format!("{w}")),
                config.width_m
            ),
        ));
    }
    Ok(())
}

fn coarse<L: ContactLaw>(run: &DropRun<L>) -> CoarseSeries {
    let mut out = CoarseSeries::default();
    let mut acc = [0.0; 4];
    let mut n = 0usize;
    let mut bin = 0usize;
    let flush = |bin: usize, acc: &mut [f64; 4], n: &mut usize, out: &mut CoarseSeries| {
        if *n > 0 {
            let k = *n as f64;
            out.t_s.push((bin as f64 + 0.5) * COARSE_INTERVAL_S);
            out.depth_m.push(acc[1] / k);
            out.velocity_m_per_s.push(acc[2] / k);
            out.force_y_n.push(acc[3] / k);
        }
        *acc = [0.0; 4];
        *n = 0;
    };
    for s in run.record().samples.iter().filter(|s| s.t_s >= 0.0) {
        let b = (s.t_s / COARSE_INTERVAL_S) as usize;
        if b != bin {
            flush(bin, &mut acc, &mut n, &mut out);
            bin = b;
        }
        acc[0] += s.t_s;
        acc[1] += s.depth_m;
        acc[2] += s.velocity_m_per_s;
        acc[3] += s.force_y_n;
        n += 1;
    }
    flush(bin, &mut acc, &mut n, &mut out);
    out
}

fn crop(p: &ForcePicture, x_c: f64) -> ForcePicture {
    let half = 3.0 * PROJECTILE.diameter;
    let keep: Vec<usize> = (0..p.x_m.len())
        .filter(|&i| (p.x_m[i] - x_c).abs() <= half)
        .collect();
    let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    ForcePicture {
        t_s: p.t_s,
        x_m: pick(&p.x_m),
        y_m: pick(&p.y_m),
        radius_m: pick(&p.radius_m),
        species: keep.iter().map(|&i| p.species[i]).collect(),
        force_sum_n: pick(&p.force_sum_n),
    }
}

/// The drop configuration of `member` on a bed of width `width_m`.
pub fn drop_config(member: &Member, width_m: f64) -> DropConfig {
    DropConfig {
        v0_m_per_s: member.v0_m_per_s,
        impact_x_m: Some(0.5 * width_m + member.impact_offset_m),
        duration_s: member.duration_s,
        dt_s: member.dt_s,
        integrator: member.integrator,
        preset: member.preset.clone(),
        normal_damping: Some(member.normal_damping),
        picture_times_s: if member.figure_run {
            vec![0.01, 0.05, 0.2]
        } else {
            Vec::new()
        },
        relax_s: match (member.change, member.calibration) {
            (Some(c), _) if c.knob == Knob::Stiffness => STIFFNESS_RELAX_S,
            (_, Some(_)) => STIFFNESS_RELAX_S,
            _ => 0.0,
        },
        projectile: match member.change {
            Some(c) if c.knob == Knob::ProjectileMass => DiskKind {
                mass: PROJECTILE.mass * c.value,
                ..PROJECTILE
            },
            _ => PROJECTILE,
        },
        ..DropConfig::default()
    }
}

/// The bed numbers a member keeps of the bed it drops on (`width_m`: the box width, m).
fn bed_numbers_of(particles: &Particles, width_m: f64) -> BedNumbers {
    let metrics = bed_metrics(particles, width_m, 0.0);
    BedNumbers {
        height_over_d1: metrics.height_over_d1_half_bulk,
        area_fraction_bulk: metrics.area_fraction_bulk,
        grains: particles.len(),
    }
}

/// Runs `member` (its bed first if needed) and returns its result. Does not write the
/// result: see [`CampaignDir::result`] and [`write_atomic`].
pub fn run_member(
    dir: &CampaignDir,
    member: &Member,
    progress: &mut dyn ProgressSink,
) -> Result<MemberResult, ScenarioError> {
    if let Some(spec) = member.law {
        return run_member_under_law(dir, member, spec, progress);
    }
    let mut bed = member_bed(dir, member, progress)?;
    if let Some(cell) = member.cell {
        cell.set_grain_inertia(&mut bed)?;
    }
    let width = member.bed.width_d1 * SMALL_GRAIN.diameter;
    let bed_numbers = bed_numbers_of(bed.particles(), width);
    let config = drop_config(member, width);
    config.validate()?;
    let law = bed.law().with_normal_damping(member.normal_damping);
    let drop_law = match (member.change, member.calibration, member.cell) {
        (Some(change), _, _) => change.law(law),
        (None, Some(tag), _) => tag.values.drop_law(law),
        (None, None, Some(cell)) => cell.law(law),
        (None, None, None) => DropLaw::Pc04(law),
    };
    // one monomorphised drop per law
    crate::match_law!(DropLaw, drop_law, |l| finish_member(
        member,
        bed_numbers,
        DropRun::with_law(bed, l, config)?,
        progress,
    ))
}

/// [`run_member`] for a member under a law file's law: its own bed (`KEY_law-CRC.snap`,
/// prepared under that law) and its drop under it.
fn run_member_under_law(
    dir: &CampaignDir,
    member: &Member,
    spec: LawSpec,
    progress: &mut dyn ProgressSink,
) -> Result<MemberResult, ScenarioError> {
    let path = dir.bed_file(member)?;
    let config = member.bed.config();
    if let Ok((bed, _)) = load_any_bed(&path, None) {
        // a bed file that reads is used only if it is the planned bed
        planned_bed(&path, &config, bed.particles(), bed.walls())?;
        if bed.law_name() != spec.name() {
            return Err(not_planned(
                &path,
                format!(
                    "it was prepared under {}, the plan's bed under {}",
                    bed.law_name(),
                    spec.name()
                ),
            ));
        }
    } else {
        let bytes = crate::match_law!(LawSpec, spec, |l| config
            .with_law(l)
            .prepare(progress)?
            .snapshot()
            .to_bytes()?);
        write_atomic(&path, &bytes)?;
    }
    // every member starts from the saved bed, also the one that prepared it
    let (bed, _) = load_any_bed(&path, None)?;
    let width = member.bed.width_d1 * SMALL_GRAIN.diameter;
    let bed_numbers = bed_numbers_of(bed.particles(), width);
    let config = drop_config(member, width);
    config.validate()?;
    crate::match_law!(LawSpec, spec, |l| {
        let run = DropRun::on_loaded_bed(bed, l, config)?;
        finish_member(member, bed_numbers, run, progress)
    })
}

/// Runs the launched drop of `member` and keeps what the collection needs.
fn finish_member<L: ContactLaw>(
    member: &Member,
    bed_numbers: BedNumbers,
    mut run: DropRun<L>,
    progress: &mut dyn ProgressSink,
) -> Result<MemberResult, ScenarioError> {
    run.run(progress)?;
    let full_spectrum = force_spectrum(&run);
    let summary = summarize_with_spectrum(&run, "completed", full_spectrum.as_ref());
    let rec = run.record();
    let spectrum = full_spectrum.map(|s| {
        let keep = s
            .frequency_hz
            .iter()
            .take_while(|&&f| f <= SPECTRUM_MAX_HZ)
            .count();
        Spectrum {
            frequency_hz: s.frequency_hz[..keep].to_vec(),
            power: s.power[..keep].to_vec(),
        }
    });
    let force_counts = run
        .config()
        .pdf_times_s
        .iter()
        .map(|&t| ForceCounts {
            t_s: t,
            counts: force_counts(&rec.pooled_normal_forces(t)),
        })
        .collect();
    let figure = member.figure_run.then(|| {
        let after: Vec<_> = rec.samples.iter().filter(|s| s.t_s >= 0.0).collect();
        FigureData {
            force_t_s: after.iter().map(|s| s.t_s).collect(),
            force_y_n: after.iter().map(|s| s.force_y_n).collect(),
            contacts: rec.projectile_contacts.clone(),
            pictures: rec
                .pictures
                .iter()
                .map(|p| crop(p, run.impact_x()))
                .collect(),
        }
    });
    Ok(MemberResult {
        member: member.clone(),
        summary,
        bed: bed_numbers,
        series: coarse(&run),
        spectrum,
        force_counts,
        figure,
    })
}

/// Runs `member` unless its result is already there, and writes the result atomically.
/// Returns the result and whether it was computed now.
pub fn ensure_member(
    dir: &CampaignDir,
    member: &Member,
    progress: &mut dyn ProgressSink,
) -> Result<(MemberResult, bool), ScenarioError> {
    if let Some(r) = dir.load_finished(member)? {
        return Ok((r, false));
    }
    dir.check_writable()?;
    let result = run_member(dir, member, progress)?;
    let json = serde_json::to_vec(&result)
        .map_err(|e| ScenarioError::Analysis(format!("serialising {}: {e}", member.id)))?;
    let path = dir.result(member);
    if path.extension().is_some_and(|e| e == "gz") {
        let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
        gz.write_all(&json)
            .and_then(|()| gz.finish())
            .map_err(|e| ScenarioError::io(&path, e))
            .and_then(|bytes| write_atomic(&path, &bytes))?;
    } else {
        write_atomic(&path, &json)?;
    }
    Ok((result, true))
}

#[cfg(test)]
mod tests {
    use crate::reproduce::knob::{Knob, ModelChange, STIFFNESS_RELAX_S};
    use crate::reproduce::plan::{Plan, PlanSizes};

    #[test]
    fn the_mass_and_stiffness_knobs_change_the_drop_and_nothing_else() {
        let p = Plan::new(PlanSizes::sensitivity().with_preset(&crate::step_preset::FAST));
        // the drop: the mass knob scales the projectile's mass only, the stiffness knob relaxes
        let member = |knob, value| {
            p.members
                .iter()
                .find(|m| m.change == Some(ModelChange { knob, value }))
                .unwrap()
        };
        let heavy = crate::reproduce::member::drop_config(member(Knob::ProjectileMass, 2.0), 1.0);
        assert_eq!(heavy.projectile.mass, 2.0 * crate::grains::PROJECTILE.mass);
        assert_eq!(
            heavy.projectile.diameter,
            crate::grains::PROJECTILE.diameter
        );
        assert_eq!(heavy.relax_s, 0.0);
        let stiff = crate::reproduce::member::drop_config(member(Knob::Stiffness, 0.5), 1.0);
        assert_eq!(stiff.relax_s, STIFFNESS_RELAX_S);
        assert_eq!(stiff.projectile, crate::grains::PROJECTILE);
    }
}
