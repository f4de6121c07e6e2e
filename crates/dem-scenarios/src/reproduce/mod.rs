//! PC04's reproduction as a campaign of independent, seeded ensemble members
//! (`dem reproduce`): the plan, one member's run and compact result, the ensemble statistics
//! and the P1–P9 table; the paired equivalence of two campaigns (another time step). Members
//! are written atomically, so a campaign can be killed and resumed, or spread over a batch
//! scheduler, and collected into the same table.
//!
//! The files in layers, each taking only from those above it (and from `crate::stats`):
//! - [`pc04`]: the paper's numbers;
//! - [`variant`], [`bed_spec`]: a member's variant and bed;
//! - [`drop_law`], [`knob`]: the sensitivity study's vocabulary; [`parameter`]: the
//!   calibration's; [`factorial`]: the factorial map's cells;
//! - [`plan`]: the plan's types; [`layout`]: how [`plan::Plan::new`] lays the members out;
//! - [`result`]: a member's result (`members/*.json`); [`cluster_files`]: atomic writes,
//!   host name, lock owner; [`campaign_dir`]: the campaign folder;
//! - [`member`]: running one member;
//! - [`ensemble`]: the statistics of one (variant, v₀); [`provenance`]: where a campaign ran;
//! - [`table`]: the P1–P9 table (`summary.json`);
//! - the studies: [`sensitivity`], [`factorial_summary`], [`equivalence`],
//!   [`bed_equivalence`].

pub mod bed_equivalence;
pub mod bed_spec;
pub mod campaign_dir;
pub mod cluster_files;
pub mod drop_law;
pub mod ensemble;
pub mod equivalence;
pub mod factorial;
pub mod factorial_summary;
pub mod knob;
pub mod layout;
pub mod member;
pub mod parameter;
pub mod pc04;
pub mod plan;
pub mod provenance;
pub mod result;
pub mod sensitivity;
#[cfg(test)]
pub(crate) mod synthetic;
pub mod table;
pub mod variant;
