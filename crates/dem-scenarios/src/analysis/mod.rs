//! The paper's observables (physics-spec §5) as pure functions of recorded data.

pub mod fits;
pub mod force_pdf;
pub mod force_tail;
pub mod kinematics;
pub mod psd;
