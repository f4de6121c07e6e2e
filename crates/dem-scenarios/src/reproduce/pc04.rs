//! PC04's numbers, each once: the impact speeds of the campaign, α, the reference values of
//! the P1–P9 table and the bed PC04 states. Every other file takes them from here.

/// PC04's impact speeds, m/s (Fig. 2).
pub const PC04_SPEEDS_M_PER_S: [f64; 7] = [1.12, 1.50, 2.00, 2.38, 3.00, 3.63, 4.00];
/// Impact speed of Figs. 3–4 and of the variant study, m/s.
pub const V238: f64 = 2.38;
/// Impact speed of Fig. 5, m/s.
pub const V112: f64 = 1.12;

/// PC04's α in A/g = α v₀, s/cm (Fig. 2b inset).
pub const PC04_ALPHA_S_PER_CM: f64 = 0.0064;
/// The error PC04 gives on α, s/cm.
pub const PC04_ALPHA_ERR_S_PER_CM: f64 = 0.0001;

/// PC04's stopping time, s (P2: about 1/(α g), independent of v₀).
pub const PC04_T_STOP_S: f64 = 0.15;
/// PC04's exponent of the F_y power spectrum, 1 (P4).
pub const PC04_PSD_EXPONENT: f64 = 2.1;
/// PC04's ⟨F_y⟩ over 0.100–0.108 s at 238 cm/s, one run, N (P5).
pub const PC04_MEAN_FORCE_FIG4_N: f64 = 0.57;
/// PC04's slope dF*/dv₀ of the P(F) crossover, mN s/cm (P7).
pub const PC04_F_STAR_SLOPE_MN_S_PER_CM: f64 = 0.047;

/// The bed height PC04 states, in small diameters d₁.
pub const PC04_HEIGHT_D1: f64 = 65.0;
/// The bulk area fraction PC04 states.
pub const PC04_AREA_FRACTION: f64 = 0.81;
/// PC04's box width, d₁ (W = 225 d₁ = 1.026 m).
pub const PC04_WIDTH_D1: f64 = 225.0;

/// Standard gravity of the scene, m/s² (|g| of `SimParams::default()`).
pub const GRAVITY_M_PER_S2: f64 = 9.81;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_numbers_agree_with_the_scene() {
        let g = dem_core::world::SimParams::default().gravity;
        assert_eq!((g.x, -g.y), (0.0, GRAVITY_M_PER_S2));
        assert_eq!(
            PC04_WIDTH_D1 * crate::grains::SMALL_GRAIN.diameter,
            crate::grains::PC04_WIDTH
        );
        assert!(PC04_SPEEDS_M_PER_S.contains(&V112) && PC04_SPEEDS_M_PER_S.contains(&V238));
        // the labels written from these constants read as the literals they replace
        assert_eq!(
            format!("{PC04_ALPHA_S_PER_CM} ± {PC04_ALPHA_ERR_S_PER_CM} s/cm"),
            "0.0064 ± 0.0001 s/cm"
        );
    }
}
