//! The paper's observables ([physics §5](dem_core::physics)) as pure functions of recorded data.

pub mod fits;
pub mod force_pdf;
pub mod force_tail;
pub mod kinematics;
pub mod psd;
