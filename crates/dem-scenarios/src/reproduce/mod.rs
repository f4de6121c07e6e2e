//! PC04's reproduction as a campaign of independent, seeded ensemble members
//! (`dem reproduce`): the plan, one member's run and compact result, the ensemble statistics
//! and the P1–P8 table; the paired equivalence of two campaigns (another time step). Members are written atomically, so a campaign can be killed and
//! resumed, or spread over a batch scheduler, and collected into the same table.

pub mod bed_equivalence;
pub mod ensemble;
pub mod equivalence;
pub mod member;
pub mod plan;
pub mod sensitivity;
pub mod table;
