//! Versioned, checksummed snapshots of the full state.
//!
//! File layout (little endian): magic `b"DEMSNAP\0"` (8 bytes), format version (u32), payload
//! length (u64), CRC-32 of the payload (u32), payload. The payload is a bincode encoding of
//! [`Snapshot`] (with the law's type name); bincode is used only inside this module so the
//! codec can be swapped without touching callers. Writes go to a temporary file that is
//! renamed over the target, so a crash never leaves a half-written snapshot.

use std::io::Write;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::DemError;
use crate::law::ContactLaw;
use crate::params::SimParams;
use crate::particles::Particles;
use crate::sleep::SleepState;
use crate::walls::Wall;

/// Magic bytes at the start of every snapshot file.
pub const MAGIC: &[u8; 8] = b"DEMSNAP\0";
/// Current format version: 4 (the sleep state, the particle-id counter). Older files are
/// still read, with sleeping off and the id counter one past the largest id present: version
/// 3 (the body-acceleration field), version 2 (walls with a velocity,
/// [`SimParams::max_impact_speed`]) also without a body field, version 1 also with walls at
/// rest and the impact speed
/// [`DEFAULT_MAX_IMPACT_SPEED`](crate::params::DEFAULT_MAX_IMPACT_SPEED).
pub const FORMAT_VERSION: u32 = 4;

/// Oldest format version this build reads.
pub const OLDEST_FORMAT_VERSION: u32 = 1;
/// Largest payload accepted when loading, bytes (1 GiB).
pub const MAX_PAYLOAD: u64 = 1 << 30;
const HEADER_LEN: usize = 8 + 4 + 8 + 4;
/// Largest snapshot file, bytes: the largest payload and its header.
pub const MAX_FILE_BYTES: u64 = MAX_PAYLOAD + HEADER_LEN as u64;

/// The state of a world that a run continues from bit-identically: the scene, its clock, the
/// body-acceleration field and the far-field sleep state. Not in it: a contact law's
/// per-contact history (it restarts from zero;
/// [`World::from_snapshot`](crate::world::World::from_snapshot) warns for a law that has
/// one).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot<L> {
    /// Particles (including the last forces, needed by the integrator).
    pub particles: Particles,
    /// Walls.
    pub walls: Vec<Wall>,
    /// Contact law and its parameters.
    pub law: L,
    /// Simulation parameters.
    pub params: SimParams,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Whether the stored forces belong to the stored state.
    pub forces_valid: bool,
    /// Largest overlap ratio seen so far.
    pub max_overlap_ratio_seen: f64,
    /// Body acceleration (x, y) per particle, m/s²: both empty when off, else one entry per
    /// particle.
    pub body_acceleration: [Vec<f64>; 2],
    /// Far-field sleeping, when on.
    pub sleep: Option<SleepState>,
    /// The id the next added particle gets ([`Particles::next_id`]): ids are never reused.
    pub next_particle_id: u32,
}

#[derive(Serialize, Deserialize)]
struct Payload<L> {
    law_type: String,
    snapshot: Snapshot<L>,
}

/// Format 3's payload: no sleep state, no id counter.
#[derive(Deserialize)]
struct PayloadV3<L> {
    law_type: String,
    snapshot: SnapshotV3<L>,
}

/// Format 3's snapshot: format 2's fields, then the body field (bincode writes a nested
/// struct as its fields in order, so this reads the flat layout format 3 wrote).
#[derive(Deserialize)]
struct SnapshotV3<L> {
    common: SnapshotV2<L>,
    body_acceleration: [Vec<f64>; 2],
}

impl<L> PayloadV3<L> {
    fn upgrade(self) -> Payload<L> {
        let SnapshotV3 {
            common: s,
            body_acceleration,
        } = self.snapshot;
        Payload {
            law_type: self.law_type,
            snapshot: Snapshot {
                particles: s.particles,
                walls: s.walls,
                law: s.law,
                params: s.params,
                time: s.time,
                step: s.step,
                forces_valid: s.forces_valid,
                max_overlap_ratio_seen: s.max_overlap_ratio_seen,
                body_acceleration,
                sleep: None,
                next_particle_id: 0,
            },
        }
    }
}

/// Format 2's payload: no body-acceleration field.
#[derive(Deserialize)]
struct PayloadV2<L> {
    law_type: String,
    snapshot: SnapshotV2<L>,
}

#[derive(Deserialize)]
struct SnapshotV2<L> {
    particles: Particles,
    walls: Vec<Wall>,
    law: L,
    params: SimParams,
    time: f64,
    step: u64,
    forces_valid: bool,
    max_overlap_ratio_seen: f64,
}

impl<L> PayloadV2<L> {
    /// Format 3 without a body field.
    fn upgrade(self) -> Payload<L> {
        PayloadV3 {
            law_type: self.law_type,
            snapshot: SnapshotV3 {
                common: self.snapshot,
                body_acceleration: Default::default(),
            },
        }
        .upgrade()
    }
}

/// Format 1's payload: walls without a velocity, parameters without an impact speed.
#[derive(Deserialize)]
struct PayloadV1<L> {
    law_type: String,
    snapshot: SnapshotV1<L>,
}

#[derive(Deserialize)]
struct SnapshotV1<L> {
    particles: Particles,
    walls: Vec<WallV1>,
    law: L,
    params: SimParamsV1,
    time: f64,
    step: u64,
    forces_valid: bool,
    max_overlap_ratio_seen: f64,
}

#[derive(Deserialize)]
struct WallV1 {
    point: nalgebra::Vector2<f64>,
    normal: nalgebra::Vector2<f64>,
}

#[derive(Deserialize)]
struct SimParamsV1 {
    dt: f64,
    gravity: nalgebra::Vector2<f64>,
    integrator: crate::integrate::Integrator,
    skin: f64,
    max_overlap_ratio: f64,
    time_step_guard: crate::guard::TimeStepGuard,
    drag_rate: f64,
}

impl<L> PayloadV1<L> {
    /// Format 2 with the walls at rest and the default impact speed.
    fn upgrade(self) -> Payload<L> {
        let s = self.snapshot;
        let p = s.params;
        PayloadV2 {
            law_type: self.law_type,
            snapshot: SnapshotV2 {
                particles: s.particles,
                walls: s
                    .walls
                    .into_iter()
                    .map(|w| Wall {
                        point: w.point,
                        normal: w.normal,
                        velocity: nalgebra::Vector2::zeros(),
                    })
                    .collect(),
                law: s.law,
                params: SimParams {
                    dt: p.dt,
                    gravity: p.gravity,
                    integrator: p.integrator,
                    skin: p.skin,
                    max_overlap_ratio: p.max_overlap_ratio,
                    time_step_guard: p.time_step_guard,
                    drag_rate: p.drag_rate,
                    max_impact_speed: crate::params::DEFAULT_MAX_IMPACT_SPEED,
                },
                time: s.time,
                step: s.step,
                forces_valid: s.forces_valid,
                max_overlap_ratio_seen: s.max_overlap_ratio_seen,
            },
        }
        .upgrade()
    }
}

fn err(path: &Path, reason: impl Into<String>) -> DemError {
    DemError::Snapshot {
        path: path.display().to_string(),
        reason: reason.into(),
    }
}

/// The header checked (magic, version, length, checksum): the format version and the payload.
fn checked_payload<'b>(bytes: &'b [u8], path: &Path) -> Result<(u32, &'b [u8]), DemError> {
    if bytes.len() < HEADER_LEN && bytes.starts_with(MAGIC) {
        return Err(err(
            path,
            format!(
                "truncated: {} bytes, shorter than the {HEADER_LEN}-byte header",
                bytes.len()
            ),
        ));
    }
    if bytes.len() < HEADER_LEN || &bytes[..8] != MAGIC {
        return Err(err(path, "not a dem snapshot (bad magic bytes)"));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if !(OLDEST_FORMAT_VERSION..=FORMAT_VERSION).contains(&version) {
        return Err(err(
            path,
            format!(
                "format version {version} is not supported (this build reads \
                 {OLDEST_FORMAT_VERSION} to {FORMAT_VERSION})"
            ),
        ));
    }
    let len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let crc = u32::from_le_bytes(bytes[20..24].try_into().expect("4 bytes"));
    let body = &bytes[HEADER_LEN..];
    if len > MAX_PAYLOAD || len != body.len() as u64 {
        return Err(err(
            path,
            format!(
                "truncated or corrupted: header says {len} payload bytes, file has {}",
                body.len()
            ),
        ));
    }
    if crc32fast::hash(body) != crc {
        return Err(err(path, "checksum mismatch: the file is corrupted"));
    }
    Ok((version, body))
}

/// The type name of the contact law a snapshot was written with (as
/// `std::any::type_name` spells it), from a checked file's bytes: which
/// `Snapshot::<L>::from_bytes` can read it.
pub fn law_type_of(bytes: &[u8], path: &Path) -> Result<String, DemError> {
    let (_, body) = checked_payload(bytes, path)?;
    let config = bincode::config::standard().with_limit::<{ MAX_PAYLOAD as usize }>();
    // the payload's first field, in every format version
    let (name, _): (String, usize) = bincode::serde::decode_from_slice(body, config)
        .map_err(|e| err(path, format!("cannot decode payload: {e}")))?;
    Ok(name)
}

impl<L: ContactLaw + Serialize + DeserializeOwned> Snapshot<L> {
    /// Encodes the snapshot into the file format above.
    pub fn to_bytes(&self) -> Result<Vec<u8>, DemError> {
        let payload = Payload {
            law_type: std::any::type_name::<L>().to_string(),
            snapshot: self.clone(),
        };
        let body = bincode::serde::encode_to_vec(&payload, bincode::config::standard())
            .map_err(|e| err(Path::new("<memory>"), format!("encoding failed: {e}")))?;
        let mut out = Vec::with_capacity(HEADER_LEN + body.len());
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(body.len() as u64).to_le_bytes());
        out.extend_from_slice(&crc32fast::hash(&body).to_le_bytes());
        out.extend_from_slice(&body);
        Ok(out)
    }

    /// Decodes bytes written by [`Snapshot::to_bytes`]; `path` is only used in messages.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Self, DemError> {
        let (version, body) = checked_payload(bytes, path)?;
        let config = bincode::config::standard().with_limit::<{ MAX_PAYLOAD as usize }>();
        let decode_error = |e| err(path, format!("cannot decode payload: {e}"));
        let (payload, used): (Payload<L>, usize) = match version {
            1 => {
                let (old, used): (PayloadV1<L>, usize) =
                    bincode::serde::decode_from_slice(body, config).map_err(decode_error)?;
                (old.upgrade(), used)
            }
            2 => {
                let (old, used): (PayloadV2<L>, usize) =
                    bincode::serde::decode_from_slice(body, config).map_err(decode_error)?;
                (old.upgrade(), used)
            }
            3 => {
                let (old, used): (PayloadV3<L>, usize) =
                    bincode::serde::decode_from_slice(body, config).map_err(decode_error)?;
                (old.upgrade(), used)
            }
            _ => bincode::serde::decode_from_slice(body, config).map_err(decode_error)?,
        };
        if used != body.len() {
            return Err(err(path, "trailing bytes after the payload"));
        }
        if payload.law_type != std::any::type_name::<L>() {
            return Err(err(
                path,
                format!(
                    "written with contact law {}, but {} was expected",
                    payload.law_type,
                    std::any::type_name::<L>()
                ),
            ));
        }
        let mut s = payload.snapshot;
        let n = s.particles.len();
        let p = &s.particles;
        let lengths = [
            p.id.len(),
            p.y.len(),
            p.vx.len(),
            p.vy.len(),
            p.omega.len(),
            p.fx.len(),
            p.fy.len(),
            p.torque.len(),
            p.radius.len(),
            p.mass.len(),
            p.inv_mass.len(),
            p.inertia.len(),
            p.inv_inertia.len(),
            p.species.len(),
            p.fixed.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(err(path, "inconsistent particle arrays"));
        }
        let mut ids = s.particles.id.clone();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(err(path, format!("particle id {} is used twice", w[0])));
        }
        s.particles.restore_next_id(s.next_particle_id);
        s.next_particle_id = s.particles.next_id();
        let [ax, ay] = &s.body_acceleration;
        if ax.len() != ay.len() || !(ax.is_empty() || ax.len() == n) {
            return Err(err(
                path,
                format!(
                    "body-acceleration field of {} and {} entries for {n} particles (both \
                     empty, or one per particle)",
                    ax.len(),
                    ay.len()
                ),
            ));
        }
        Ok(s)
    }

    /// Writes atomically: a temporary file beside `path` that this call alone created
    /// (`create_new`, a name unique to the process and the call, so a link planted beside
    /// `path` is never followed and two savers never share one), fsync, then rename. A
    /// destination that is a symbolic link or not a regular file is refused.
    pub fn save(&self, path: &Path) -> Result<(), DemError> {
        static SAVES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
        let bytes = self.to_bytes()?;
        let io = |source| DemError::Io {
            path: path.display().to_string(),
            source,
        };
        let file_name = path
            .file_name()
            .ok_or_else(|| err(path, "path has no file name"))?;
        // a rename would replace whatever is there: only ever a regular file, never a link
        if let Ok(m) = std::fs::symlink_metadata(path) {
            if m.file_type().is_symlink() {
                return Err(err(
                    path,
                    "is a symbolic link: refusing to write through it or replace it",
                ));
            }
            if !m.file_type().is_file() {
                return Err(err(
                    path,
                    "exists and is not a regular file (a folder, FIFO, device or socket): refusing to replace it",
                ));
            }
        }
        let (mut f, tmp) = loop {
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.subsec_nanos());
            let call = SAVES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let mut tmp_name = std::ffi::OsString::from(".");
            tmp_name.push(file_name);
            tmp_name.push(format!(".{}.{call}.{nanos}.tmp", std::process::id()));
            let tmp = path.with_file_name(tmp_name);
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&tmp)
            {
                Ok(f) => break (f, tmp),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && call < 1 << 20 => {}
                Err(e) => return Err(io(e)),
            }
        };
        let written = f
            .write_all(&bytes)
            .and_then(|()| f.sync_all())
            .and_then(|()| std::fs::rename(&tmp, path));
        if written.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        written.map_err(io)
    }

    /// Reads and validates a snapshot file.
    pub fn load(path: &Path) -> Result<Self, DemError> {
        let meta = std::fs::metadata(path).map_err(|source| DemError::Io {
            path: path.display().to_string(),
            source,
        })?;
        if meta.len() > MAX_FILE_BYTES {
            return Err(err(
                path,
                format!("file of {} bytes is too large", meta.len()),
            ));
        }
        let bytes = std::fs::read(path).map_err(|source| DemError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_bytes(&bytes, path)
    }
}
