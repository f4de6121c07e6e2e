//! The instruction set of the hot loops, chosen at run time.
//!
//! The repository builds for the generic target of the toolchain (x86-64: SSE2), so a binary
//! runs on any CPU of its architecture. The step's per-range work (drift, contact forces,
//! kick) is compiled once per [`SimdPath`] and the best one the CPU supports runs, detected
//! once. The paths compute the same operations in the same order — Rust never contracts a
//! multiply and an add into a fused multiply-add on its own, and the code calls no
//! `mul_add` — so every path gives the same bits (`tests/physics/simd_paths.rs` checks it).
//! [`force`] pins a path (tests, benchmarks).

use std::sync::atomic::{AtomicU8, Ordering};

use serde::{Deserialize, Serialize};

use crate::error::DemError;

/// A compiled version of the hot loops.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SimdPath {
    /// The toolchain's baseline for the target (x86-64: SSE2).
    Generic,
    /// x86-64 with AVX2 (256-bit vectors and gathers), no FMA.
    Avx2,
    /// x86-64 with AVX-512F (512-bit vectors and gathers), no FMA.
    Avx512,
}

impl SimdPath {
    /// Every path, best first.
    pub const ALL: [SimdPath; 3] = [SimdPath::Avx512, SimdPath::Avx2, SimdPath::Generic];

    /// Its name in reports (`dem bench --json`'s `simd_path`).
    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Generic => "generic",
            SimdPath::Avx2 => "avx2",
            SimdPath::Avx512 => "avx512",
        }
    }

    /// Whether this CPU can run the path.
    pub fn supported(self) -> bool {
        match self {
            SimdPath::Generic => true,
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The best path this CPU supports.
    pub fn detected() -> Self {
        Self::ALL
            .into_iter()
            .find(|p| p.supported())
            .unwrap_or(SimdPath::Generic)
    }

    fn code(self) -> u8 {
        match self {
            SimdPath::Generic => 1,
            SimdPath::Avx2 => 2,
            SimdPath::Avx512 => 3,
        }
    }
}

/// 0: not forced; otherwise [`SimdPath::code`].
static FORCED: AtomicU8 = AtomicU8::new(0);

/// Pins the path every world of this process runs (`None`: the detected best again). Errors
/// if the CPU cannot run it.
pub fn force(path: Option<SimdPath>) -> Result<(), DemError> {
    if let Some(p) = path {
        if !p.supported() {
            return Err(DemError::InvalidParameter {
                field: "simd path (this CPU lacks its instructions)",
                value: f64::from(p.code()),
                allowed: "a path SimdPath::supported() accepts",
            });
        }
    }
    FORCED.store(path.map_or(0, SimdPath::code), Ordering::Relaxed);
    Ok(())
}

/// The path the hot loops take now: the forced one, else the detected best.
pub fn active() -> SimdPath {
    match FORCED.load(Ordering::Relaxed) {
        1 => SimdPath::Generic,
        2 => SimdPath::Avx2,
        3 => SimdPath::Avx512,
        _ => SimdPath::detected(),
    }
}
