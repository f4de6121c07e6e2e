//! The engine's physics, determinism and robustness tests (physics §7's ladder and more) in one
//! test binary: one link and one copy of the monomorphised engine instead of one per file,
//! which is most of the suite's compile time. Each module is one concept, named as before
//! (`cargo test --test physics t05_single_grain::` runs one of them).

mod committed_campaign;
mod committed_studies;
mod common;
mod continuation;
mod cundall_strack;
mod custom_law;
mod embedding;
mod engine_invariants;
mod fast_preset_evidence;
mod fuzz_loaders;
mod guard;
mod hertz_mindlin;
mod i1_i3_scene;
mod i4_analysis;
mod simd_paths;
mod snapshot;
mod stability;
mod t01_binary_collision;
mod t03_conservation;
mod t05_single_grain;
mod t06_friction;
mod t11_determinism;
mod t11_threads;
mod t11_threads_scenes;
mod wall_split;
