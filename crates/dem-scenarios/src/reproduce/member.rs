//! One ensemble member: prepare (or reuse) its bed, drop, and keep a compact result that the
//! collection step needs — nothing else, so that results of a whole campaign stay small.

use std::io::{Read as _, Write as _};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::analysis::force_pdf::force_counts;
use crate::analysis::psd::Spectrum;
use crate::bed_file::{load_any_bed, load_bed};
use crate::bed_metrics::bed_metrics;
use crate::drop::{DropConfig, DropRun, ForcePicture, ProjectileContact};
use crate::drop_summary::{force_spectrum, summarize_with_spectrum, DropSummary};
use crate::error::ScenarioError;
use crate::grains::{DiskKind, PROJECTILE, SMALL_GRAIN};
use crate::law_file::LawSpec;
use crate::progress::ProgressSink;
use crate::reproduce::drop_law::DropLaw;
use crate::reproduce::knob::{Knob, STIFFNESS_RELAX_S};
use crate::reproduce::plan::{Member, Plan};
use dem_core::law::ContactLaw;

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
/// [`BIN_MN`](crate::analysis::force_pdf::BIN_MN) from 0 ([physics §5.4](dem_core::physics)), so that members add up exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForceCounts {
    /// Target time, s.
    pub t_s: f64,
    /// `counts[k]`: forces in [k, k+1) × 0.5 mN.
    pub counts: Vec<u64>,
}

/// Bed measurements a member saw ([physics §6, I1](dem_core::physics); PC04 states H = 65 d₁, φ = 0.81).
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

/// Paths of a campaign folder.
#[derive(Clone, Debug)]
pub struct CampaignDir {
    /// The folder.
    pub root: PathBuf,
}

impl CampaignDir {
    /// A campaign folder at `root`.
    pub fn new(root: &Path) -> Self {
        Self {
            root: root.to_path_buf(),
        }
    }
    /// `plan.json`.
    pub fn plan(&self) -> PathBuf {
        self.root.join("plan.json")
    }
    /// Member results.
    pub fn members(&self) -> PathBuf {
        self.root.join("members")
    }
    /// Bed snapshots shared by the members.
    pub fn beds(&self) -> PathBuf {
        self.root.join("beds")
    }
    /// One JSON line per local run of the campaign (`dem reproduce`): what it cost in wall
    /// time, for the provenance.
    pub fn runs_log(&self) -> PathBuf {
        self.root.join("runs.jsonl")
    }
    /// Result file of `member`: `ID.json`, or `ID.json.gz` for the figure run, whose
    /// Fig. 1/3/4 data make it 7.5 MB of JSON (1.4 MB compressed), small enough to commit.
    pub fn result(&self, member: &Member) -> PathBuf {
        let ext = if member.figure_run { "json.gz" } else { "json" };
        self.members().join(format!("{}.{ext}", member.id))
    }

    /// Reads a result file, decompressing a `.gz` one.
    fn read_result(path: &Path) -> Option<Vec<u8>> {
        let bytes = std::fs::read(path).ok()?;
        if path.extension().is_some_and(|e| e == "gz") {
            let mut out = Vec::new();
            flate2::read::GzDecoder::new(bytes.as_slice())
                .read_to_end(&mut out)
                .ok()?;
            Some(out)
        } else {
            Some(bytes)
        }
    }
    /// Loads `plan.json`.
    pub fn load_plan(&self) -> Result<Plan, ScenarioError> {
        let path = self.plan();
        let text = std::fs::read_to_string(&path).map_err(|e| ScenarioError::io(&path, e))?;
        let plan: Plan = serde_json::from_str(&text).map_err(|e| ScenarioError::Parse {
            path: path.display().to_string(),
            line: e.line(),
            reason: dem_core::error::report(&e),
        })?;
        // every use of a plan may count on a first and a last member
        if plan.members.is_empty() {
            return Err(ScenarioError::Parse {
                path: path.display().to_string(),
                line: 0,
                reason: "the plan has no members (make it again with `dem reproduce plan`)".into(),
            });
        }
        Ok(plan)
    }
    /// The finished result of `member`, if its file is complete and belongs to this member
    /// (a half-written or foreign file counts as not done).
    pub fn finished(&self, member: &Member) -> Option<MemberResult> {
        // a figure run written before it was compressed is still found
        let plain = self.members().join(format!("{}.json", member.id));
        let bytes =
            Self::read_result(&self.result(member)).or_else(|| Self::read_result(&plain))?;
        let r: MemberResult = serde_json::from_slice(&bytes).ok()?;
        (r.member == *member).then_some(r)
    }
}

/// This machine's host name (`/proc/sys/kernel/hostname`, else `$HOSTNAME`, else
/// "localhost"), for names and locks that must be unique across the nodes of a cluster.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "localhost".into())
}

/// The holder of a lock file, as its holder writes it: one line `HOST PID`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LockOwner {
    /// Host name of the holder.
    pub host: String,
    /// Process id of the holder on that host.
    pub pid: u32,
}

impl LockOwner {
    /// This process on this host.
    pub fn this_process() -> Self {
        Self {
            host: host_name(),
            pid: std::process::id(),
        }
    }

    /// Reads a lock file's text; `None` when it is not `HOST PID` (an older or damaged lock).
    pub fn parse(text: &str) -> Option<Self> {
        let mut words = text.split_whitespace();
        let (host, pid) = (words.next()?, words.next()?.parse().ok()?);
        words.next().is_none().then(|| Self {
            host: host.to_string(),
            pid,
        })
    }

    /// The line to write into the lock file.
    pub fn line(&self) -> String {
        format!("{} {}", self.host, self.pid)
    }

    /// True when the holder is known to be gone: it ran on this host and its process no
    /// longer exists (`/proc/PID`). A holder on another host cannot be checked from here.
    pub fn is_dead(&self) -> bool {
        self.host == host_name() && !Path::new(&format!("/proc/{}", self.pid)).exists()
    }
}

/// Writes `bytes` to `path` atomically: a temporary file unique to this process beside it,
/// fsync, rename. Concurrent writers of the same content (two Slurm tasks preparing one bed)
/// cannot corrupt each other.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ScenarioError> {
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| ScenarioError::io(parent, e))?;
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    // a rename would replace whatever is there: only ever a regular file
    if std::fs::metadata(path).is_ok_and(|m| !m.file_type().is_file()) {
        return Err(ScenarioError::io(
            path,
            std::io::Error::other(
                "exists and is not a regular file (a folder, FIFO, device or socket): refusing to replace it",
            ),
        ));
    }
    // unique to this process on this host: tasks on two nodes of a shared file system may
    // have the same PID
    let tmp = parent.join(format!(
        ".{name}.{}.{}.tmp",
        host_name(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| ScenarioError::io(path, e))
}

/// Loads the member's bed from `DIR/beds/KEY.snap`, preparing and saving it first if no
/// other member has (the preparation is seeded, so every preparer writes the same bytes).
/// The bed is always the one read back from the file.
pub fn member_bed(
    dir: &CampaignDir,
    member: &Member,
    progress: &mut dyn ProgressSink,
) -> Result<dem_core::world::World<dem_core::law::Pc04Law>, ScenarioError> {
    let path = dir.beds().join(format!("{}.snap", member.bed.key()));
    if path.exists() {
        if let Ok((world, _)) = load_bed(&path, None) {
            return Ok(world);
        }
    }
    let config = member.bed.config();
    config.validate()?;
    let world = config.prepare(progress)?;
    write_atomic(&path, &world.snapshot().to_bytes()?)?;
    // every member starts from the saved bed, also the one that prepared it (counters such
    // as the list rebuilds are not part of a snapshot)
    Ok(load_bed(&path, None)?.0)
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
        relax_s: match member.change {
            Some(c) if c.knob == Knob::Stiffness => STIFFNESS_RELAX_S,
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

/// Runs `member` (its bed first if needed) and returns its result. Does not write the
/// result: see [`CampaignDir::result`] and [`write_atomic`].
pub fn run_member(
    dir: &CampaignDir,
    member: &Member,
    progress: &mut dyn ProgressSink,
) -> Result<MemberResult, ScenarioError> {
    if let Some(spec) = member.law {
        return run_member_under(dir, member, spec, progress);
    }
    let bed = member_bed(dir, member, progress)?;
    let width = member.bed.width_d1 * SMALL_GRAIN.diameter;
    let metrics = bed_metrics(bed.particles(), width, 0.0);
    let bed_numbers = BedNumbers {
        height_over_d1: metrics.height_over_d1_half_bulk,
        area_fraction_bulk: metrics.area_fraction_bulk,
        grains: bed.particles().len(),
    };
    let config = drop_config(member, width);
    config.validate()?;
    let law = bed.law().with_normal_damping(member.normal_damping);
    let drop_law = member
        .change
        .map_or(DropLaw::Pc04(law), |change| change.law(law));
    // one monomorphised drop per law
    match drop_law {
        DropLaw::Pc04(l) => finish_member(
            member,
            bed_numbers,
            DropRun::with_law(bed, l, config)?,
            progress,
        ),
        DropLaw::WallSplit(l) => finish_member(
            member,
            bed_numbers,
            DropRun::with_law(bed, l, config)?,
            progress,
        ),
        DropLaw::CundallStrack(l) => finish_member(
            member,
            bed_numbers,
            DropRun::with_law(bed, l, config)?,
            progress,
        ),
    }
}

/// [`run_member`] for a member under a law file's law: its own bed (`KEY_law-CRC.snap`,
/// prepared under that law) and its drop under it.
fn run_member_under(
    dir: &CampaignDir,
    member: &Member,
    spec: LawSpec,
    progress: &mut dyn ProgressSink,
) -> Result<MemberResult, ScenarioError> {
    let json = serde_json::to_vec(&spec)
        .map_err(|e| ScenarioError::Analysis(format!("serialising the law: {e}")))?;
    let path = dir.beds().join(format!(
        "{}_law-{:08x}.snap",
        member.bed.key(),
        crc32fast::hash(&json)
    ));
    if !path.exists() || load_any_bed(&path, None).is_err() {
        let config = member.bed.config();
        let bytes = match spec {
            LawSpec::Pc04(l) => config
                .with_law(l)
                .prepare(progress)?
                .snapshot()
                .to_bytes()?,
            LawSpec::CundallStrack(l) => config
                .with_law(l)
                .prepare(progress)?
                .snapshot()
                .to_bytes()?,
            LawSpec::HertzMindlin(l) => config
                .with_law(l)
                .prepare(progress)?
                .snapshot()
                .to_bytes()?,
        };
        write_atomic(&path, &bytes)?;
    }
    // every member starts from the saved bed, also the one that prepared it
    let (bed, _) = load_any_bed(&path, None)?;
    let width = member.bed.width_d1 * SMALL_GRAIN.diameter;
    let metrics = bed_metrics(bed.particles(), width, 0.0);
    let bed_numbers = BedNumbers {
        height_over_d1: metrics.height_over_d1_half_bulk,
        area_fraction_bulk: metrics.area_fraction_bulk,
        grains: bed.len(),
    };
    let config = drop_config(member, width);
    config.validate()?;
    match spec {
        LawSpec::Pc04(l) => {
            let run = DropRun::on_loaded_bed(bed, l, config)?;
            finish_member(member, bed_numbers, run, progress)
        }
        LawSpec::CundallStrack(l) => {
            let run = DropRun::on_loaded_bed(bed, l, config)?;
            finish_member(member, bed_numbers, run, progress)
        }
        LawSpec::HertzMindlin(l) => {
            let run = DropRun::on_loaded_bed(bed, l, config)?;
            finish_member(member, bed_numbers, run, progress)
        }
    }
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
    if let Some(r) = dir.finished(member) {
        return Ok((r, false));
    }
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
mod lock_tests {
    use super::*;

    /// A lock left by a process of this host that is gone is recognised as dead; a live one,
    /// or one on another host, is not (issue 18, class 5).
    #[test]
    fn dead_lock_owners_are_detected() {
        let me = LockOwner::this_process();
        assert_eq!(LockOwner::parse(&me.line()), Some(me.clone()));
        assert!(!me.is_dead());
        let gone = LockOwner {
            pid: u32::MAX,
            ..me.clone()
        };
        assert!(gone.is_dead());
        let elsewhere = LockOwner {
            host: format!("{}-other-node", me.host),
            pid: u32::MAX,
        };
        assert!(!elsewhere.is_dead());
        for bad in ["", "12345", "host", "host 12 extra", "host -3"] {
            assert_eq!(LockOwner::parse(bad), None, "{bad:?}");
        }
    }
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
