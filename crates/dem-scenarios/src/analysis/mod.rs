//! The paper's observables (physics-spec §5) as pure functions of recorded data.

pub mod fits;
pub mod force_pdf;
pub mod kinematics;
pub mod psd;
