//! Statistics with no PC04 type in them: sample summaries, line fits, distribution functions,
//! the TOST, the bootstrap over runs and tests on count histograms. A reader can check each
//! against a textbook without knowing the campaign; `reproduce` builds on them.

pub mod counts;
pub mod distributions;
pub mod line;
pub mod resample;
pub mod summary;
pub mod tost;

pub use counts::{ks_counts, ks_runs_permuted, pool_counts};
pub use distributions::{
    incomplete_beta, ks_p_value, normal_cdf, student_t_cdf, student_t_quantile,
};
pub use line::{line_fit, origin_fit, origin_r_squared, weighted_line_fit, LineFit};
pub use resample::{bootstrap_over_runs, bootstrap_runs, Bootstrap};
pub use summary::{finite, Stat};
pub use tost::{tost, tost_from, Tost, POWER_FACTOR, TEST_LEVEL};
