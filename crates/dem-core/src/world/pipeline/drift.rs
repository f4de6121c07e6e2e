//! The stand-alone drift stage (half kick and drift of every particle, in parallel), used
//! when the step is not fused; it tells whether the neighbour list must be rebuilt.

use crate::integrate::{drift_span, Integrator, RangeConst, RangeState};
use crate::parallel::for_each_range;
use crate::simd::{self, SimdPath};

use super::views::StoreViews;

/// Drifts every particle of `views`, cut into `ranges` threads (`bounds` is the cut, kept
/// between steps); returns whether a particle left the neighbour list's limit.
pub(crate) fn drift_all(views: StoreViews<'_>, bounds: &mut Vec<usize>, ranges: usize) -> bool {
    let n = views.state.x.len();
    if bounds.len() != ranges + 1 || bounds.last() != Some(&n) {
        *bounds = (0..=ranges).map(|t| t * n / ranges).collect();
    }
    let consts = views.consts;
    let bounds = &*bounds;
    let job = |t: usize, mut s: RangeState<'_>| {
        let c = consts.slice(bounds[t], bounds[t + 1]);
        drift_span_dispatched(&mut s, &c, bounds[t + 1] - bounds[t])
    };
    for_each_range(views.state, bounds, 0, &job, &|a, b| a || b)
}

/// Sizes the predicted-velocity buffers for `n` particles (empty for another integrator).
pub(crate) fn resize_predicted(predicted: &mut [Vec<f64>; 3], integrator: Integrator, n: usize) {
    let n = if integrator == Integrator::PredictedVelocity {
        n
    } else {
        0
    };
    for v in predicted {
        v.resize(n, 0.0);
    }
}

/// [`drift_span`] of a whole range, compiled for the instruction set [`simd::active`] names.
fn drift_span_dispatched(s: &mut RangeState<'_>, c: &RangeConst<'_>, len: usize) -> bool {
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn avx2(s: &mut RangeState<'_>, c: &RangeConst<'_>, len: usize) -> bool {
        drift_span(s, c, 0, len, None)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn avx512(s: &mut RangeState<'_>, c: &RangeConst<'_>, len: usize) -> bool {
        drift_span(s, c, 0, len, None)
    }
    match simd::active() {
        // SAFETY: `active` names a path only where the CPU has its instructions
        // (detected at run time, or checked by `simd::force`).
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 => unsafe { avx512(s, c, len) },
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx2 => unsafe { avx2(s, c, len) },
        _ => drift_span(s, c, 0, len, None),
    }
}
