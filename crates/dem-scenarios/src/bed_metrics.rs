//! Geometry of a bed: surface height, area fraction, layering ([physics §4, §5.1, I1](dem_core::physics)).

use dem_core::particles::Particles;
use serde::{Deserialize, Serialize};

use crate::grains::{M1_G_D1, SPECIES_LARGE, SPECIES_PROJECTILE, SPECIES_SMALL};

/// Area of a disk of radius `r` centred at height `yc` lying below the line y = `h`.
pub fn disk_area_below(r: f64, yc: f64, h: f64) -> f64 {
    let d = (h - yc).clamp(-r, r);
    // πR² − (R² acos(d/R) − d √(R² − d²))
    std::f64::consts::PI * r * r - (r * r * (d / r).acos() - d * (r * r - d * d).sqrt())
}

/// Area-fraction profile φ(y) in bins of `bin` (m) from y = 0, over grains whose centre lies in
/// [x_lo, x_hi) (exact disk–slab areas; the projectile is excluded).
pub fn area_fraction_profile(p: &Particles, x_lo: f64, x_hi: f64, bin: f64) -> Vec<f64> {
    let top = (0..p.len())
        .filter(|&i| p.species[i] != SPECIES_PROJECTILE)
        .map(|i| p.y[i] + p.radius[i])
        .fold(0.0, f64::max);
    let nbins = (top / bin).ceil() as usize + 1;
    let mut area = vec![0.0; nbins];
    for i in 0..p.len() {
        if p.species[i] == SPECIES_PROJECTILE || p.x[i] < x_lo || p.x[i] >= x_hi {
            continue;
        }
        let (r, yc) = (p.radius[i], p.y[i]);
        let b0 = (((yc - r) / bin).floor().max(0.0)) as usize;
        let b1 = (((yc + r) / bin).floor() as usize).min(nbins - 1);
        for (b, a) in area.iter_mut().enumerate().take(b1 + 1).skip(b0) {
            let (lo, hi) = (b as f64 * bin, (b + 1) as f64 * bin);
            *a += disk_area_below(r, yc, hi) - disk_area_below(r, yc, lo);
        }
    }
    let slab = (x_hi - x_lo) * bin;
    area.iter().map(|a| a / slab).collect()
}

/// Surface height by both definitions of [physics §5.1](dem_core::physics), m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurfaceHeights {
    /// (a) where φ(y) (bins of 0.1 d₁) drops to half its bulk value.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub half_bulk_m: f64,
    /// (b) mean over columns of width d₁ of the top (y + R) of the highest grain.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub column_top_m: f64,
    /// Bulk φ used for (a): mean of φ(y) over the middle half of the bed.
    #[serde(deserialize_with = "crate::serde_nan::f64_or_nan")]
    pub bulk_area_fraction: f64,
}

/// Surface heights over grains with centres in [x_lo, x_hi); `d1` is the small diameter (m).
pub fn surface_heights(p: &Particles, x_lo: f64, x_hi: f64, d1: f64) -> SurfaceHeights {
    let bin = 0.1 * d1;
    let phi = area_fraction_profile(p, x_lo, x_hi, bin);
    let top_bin = phi.iter().rposition(|&v| v > 0.0).unwrap_or(0);
    let (b0, b1) = (top_bin / 4, 3 * top_bin / 4);
    let bulk = if b1 > b0 {
        phi[b0..b1].iter().sum::<f64>() / (b1 - b0) as f64
    } else {
        0.0
    };
    // scan down from the top for the first bin at or above half the bulk value
    let mut half = 0.0;
    for b in (1..=top_bin).rev() {
        if phi[b - 1] >= 0.5 * bulk {
            let (y0, y1) = ((b as f64 - 0.5) * bin, (b as f64 + 0.5) * bin);
            let (f0, f1) = (phi[b - 1], phi[b]);
            half = y0 + (y1 - y0) * (f0 - 0.5 * bulk) / (f0 - f1).max(1e-300);
            break;
        }
    }
    let ncol = (((x_hi - x_lo) / d1).floor() as usize).max(1);
    let mut col_top = vec![f64::NAN; ncol];
    for i in 0..p.len() {
        if p.species[i] == SPECIES_PROJECTILE || p.x[i] < x_lo || p.x[i] >= x_hi {
            continue;
        }
        let c = (((p.x[i] - x_lo) / d1) as usize).min(ncol - 1);
        let top = p.y[i] + p.radius[i];
        if col_top[c].is_nan() || col_top[c] < top {
            col_top[c] = top;
        }
    }
    let tops: Vec<f64> = col_top.into_iter().filter(|v| v.is_finite()).collect();
    SurfaceHeights {
        half_bulk_m: half,
        column_top_m: tops.iter().sum::<f64>() / tops.len().max(1) as f64,
        bulk_area_fraction: bulk,
    }
}

/// Summary of a prepared bed ([physics §6, I1](dem_core::physics)), SI.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BedMetrics {
    /// Small grains.
    pub n_small: usize,
    /// Large grains.
    pub n_large: usize,
    /// Box width, m.
    pub width_m: f64,
    /// Surface height over the whole width, both definitions.
    pub surface: SurfaceHeights,
    /// Height (a) in units of d₁.
    pub height_over_d1_half_bulk: f64,
    /// Height (b) in units of d₁.
    pub height_over_d1_column_top: f64,
    /// Bulk area fraction (interior, from the profile).
    pub area_fraction_bulk: f64,
    /// Overall area fraction: solid area / (W × height (a)).
    pub area_fraction_overall: f64,
    /// Kinetic energy per grain, J.
    pub kinetic_energy_per_grain_j: f64,
    /// KE per grain (translation + rotation) over m₁ g d₁ (rest criterion: < 1e-4).
    pub kinetic_energy_per_grain_over_m1gd1: f64,
    /// Translational KE per grain over m₁ g d₁.
    pub translational_kinetic_energy_per_grain_over_m1gd1: f64,
    /// Largest overlap / smaller radius among current contacts.
    pub max_overlap_ratio: f64,
    /// Fraction of large grains by number in 10 cm layers from the floor: (y_lo, y_hi, fraction).
    pub large_fraction_by_layer: Vec<(f64, f64, f64)>,
}

/// Measures a bed of width `width` (m, walls at 0 and width). `max_overlap_ratio` comes from
/// the engine's last force evaluation.
pub fn bed_metrics(p: &Particles, width: f64, max_overlap_ratio: f64) -> BedMetrics {
    let grains: Vec<usize> = (0..p.len())
        .filter(|&i| p.species[i] != SPECIES_PROJECTILE)
        .collect();
    let d1 = grains
        .iter()
        .map(|&i| 2.0 * p.radius[i])
        .fold(f64::MAX, f64::min);
    let surface = surface_heights(p, 0.0, width, d1);
    let solid: f64 = grains
        .iter()
        .map(|&i| std::f64::consts::PI * p.radius[i] * p.radius[i])
        .sum();
    let per_grain = grains.len().max(1) as f64;
    let translational: f64 = grains
        .iter()
        .map(|&i| 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]))
        .sum::<f64>()
        / per_grain;
    let rotational: f64 = grains
        .iter()
        .map(|&i| 0.5 * p.inertia[i] * p.omega[i] * p.omega[i])
        .sum::<f64>()
        / per_grain;
    let ke = translational + rotational;
    let mut layers = Vec::new();
    let mut y = 0.0;
    while y + 0.1 <= surface.half_bulk_m {
        let in_layer: Vec<usize> = grains
            .iter()
            .copied()
            .filter(|&i| p.y[i] >= y && p.y[i] < y + 0.1)
            .collect();
        let large = in_layer
            .iter()
            .filter(|&&i| p.species[i] == SPECIES_LARGE)
            .count();
        layers.push((y, y + 0.1, large as f64 / in_layer.len().max(1) as f64));
        y += 0.1;
    }
    BedMetrics {
        n_small: grains
            .iter()
            .filter(|&&i| p.species[i] == SPECIES_SMALL)
            .count(),
        n_large: grains
            .iter()
            .filter(|&&i| p.species[i] == SPECIES_LARGE)
            .count(),
        width_m: width,
        surface,
        height_over_d1_half_bulk: surface.half_bulk_m / d1,
        height_over_d1_column_top: surface.column_top_m / d1,
        area_fraction_bulk: surface.bulk_area_fraction,
        area_fraction_overall: solid / (width * surface.half_bulk_m),
        kinetic_energy_per_grain_j: ke,
        kinetic_energy_per_grain_over_m1gd1: ke / M1_G_D1,
        translational_kinetic_energy_per_grain_over_m1gd1: translational / M1_G_D1,
        max_overlap_ratio,
        large_fraction_by_layer: layers,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn disk_slab_areas_sum_to_disk_area() {
        let r = 2.0;
        assert!((disk_area_below(r, 0.0, 0.0) - std::f64::consts::PI * 2.0).abs() < 1e-12);
        assert!((disk_area_below(r, 0.0, 5.0) - std::f64::consts::PI * 4.0).abs() < 1e-12);
        assert!(disk_area_below(r, 0.0, -5.0).abs() < 1e-12);
        // where the chord term matters: a cap of height R/2 (segment area R²(π/3 − √3/4))
        // and a line at R/2 above the centre (the complement); numeric integration of the
        // chord length 2√(R² − y²) at many heights
        let cap = r * r * (std::f64::consts::PI / 3.0 - 3f64.sqrt() / 4.0);
        assert!((disk_area_below(r, 0.0, -0.5 * r) - cap).abs() < 1e-12);
        assert!(
            (disk_area_below(r, 0.0, 0.5 * r) - (std::f64::consts::PI * r * r - cap)).abs() < 1e-12
        );
        for k in 1..20 {
            let h = -r + 2.0 * r * k as f64 / 20.0;
            let n = 200_000;
            let dy = (h + r) / n as f64;
            let numeric: f64 = (0..n)
                .map(|i| {
                    let y = -r + (i as f64 + 0.5) * dy;
                    2.0 * (r * r - y * y).max(0.0).sqrt() * dy
                })
                .sum();
            let exact = disk_area_below(r, 1.5, h + 1.5);
            assert!(
                (exact - numeric).abs() < 1e-6,
                "h = {h}: {exact} vs {numeric}"
            );
        }
    }

    /// A square lattice of touching disks (pitch d = 2r, 30 rows × 20 columns, one more grain
    /// on top of the first and the last column, large grains in the bottom 10 rows), against
    /// closed forms (issue 18, class 11): the columns' tops are 2 × 31 d and 18 × 30 d; φ(y) in a row is
    /// √(1 − ((y − y_c)/r)²), so the bulk mean is π/4 and half of it is reached 0.9197 r above
    /// the top full row's centre; the overall fraction is the solid area over W × that height;
    /// grains moving at 1 m/s (x) and 0.5 m/s (y) and one spinning at 10 rad/s give the
    /// translational and rotational energies per grain exactly; the layer [0, 0.1) m holds 26 rows, 10 of them
    /// large. A strip starting on a column's centre counts that column, and no other outside it.
    #[test]
    fn metrics_of_a_square_lattice() {
        use dem_core::nalgebra::Vector2;
        use dem_core::particles::ParticleSpec;
        // r = 2^-9 m: every centre, difference and ratio below is exact in binary
        let (r, m) = (1.0 / 512.0, 4.9e-5);
        let d = 2.0 * r;
        let (rows, cols) = (30, 20);
        let mut p = Particles::new();
        let at = |c: usize, k: usize| Vector2::new((c as f64 + 0.5) * d, (k as f64 + 0.5) * d);
        for k in 0..rows {
            for c in 0..cols {
                let species = if k < 10 { SPECIES_LARGE } else { SPECIES_SMALL };
                p.push(ParticleSpec::at_rest(at(c, k), r, m, species))
                    .unwrap();
            }
        }
        for c in [0, cols - 1] {
            p.push(ParticleSpec::at_rest(at(c, rows), r, m, SPECIES_SMALL))
                .unwrap();
        }
        p.vx[0] = 1.0;
        p.vy[2] = 0.5;
        p.omega[1] = 10.0;
        let width = cols as f64 * d;
        let b = bed_metrics(&p, width, 0.0);
        let n = p.len() as f64;
        assert_eq!((b.n_small, b.n_large), (402, 200));
        let tops = (2.0 * 31.0 + 18.0 * 30.0) / 20.0 * d;
        assert!((b.surface.column_top_m - tops).abs() < 1e-12, "{b:?}");
        let pi = std::f64::consts::PI;
        assert!((b.area_fraction_bulk - pi / 4.0).abs() < 0.01, "{b:?}");
        let u = (1.0 - (pi / 8.0) * (pi / 8.0)).sqrt(); // 0.9197
        let half = (rows as f64 - 0.5) * d + u * r;
        // the binned estimator reads 0.005 d low here (bins of 0.1 d, interpolated)
        assert!(
            (b.surface.half_bulk_m - half).abs() < 0.01 * d,
            "{} vs {half}",
            b.surface.half_bulk_m
        );
        let overall = n * pi * r * r / (width * b.surface.half_bulk_m);
        assert!((b.area_fraction_overall - overall).abs() < 1e-12);
        let translational = 0.5 * m * (1.0 + 0.25) / n;
        let rotational = 0.5 * (0.5 * m * r * r) * 100.0 / n;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(
            b.kinetic_energy_per_grain_j,
            translational + rotational
        ));
        assert!(close(
            b.kinetic_energy_per_grain_over_m1gd1,
            (translational + rotational) / M1_G_D1
        ));
        assert!(close(
            b.translational_kinetic_energy_per_grain_over_m1gd1,
            translational / M1_G_D1
        ));
        assert!(close(b.height_over_d1_column_top, tops / d));
        assert!((b.height_over_d1_half_bulk - half / d).abs() < 0.01);
        assert_eq!(b.large_fraction_by_layer.len(), 1);
        let (lo, hi, large) = b.large_fraction_by_layer[0];
        assert_eq!((lo, hi), (0.0, 0.1));
        assert_eq!(large, 200.0 / 520.0);
        // a strip from column 0's centre: 19 columns, column 0 (31 d) in the first, columns 18
        // and 19 (30 d and 31 d) in the last
        let strip = surface_heights(&p, 0.5 * d, width, d);
        let want = (2.0 * 31.0 + 17.0 * 30.0) / 19.0 * d;
        assert!((strip.column_top_m - want).abs() < 1e-12, "{strip:?}");
        // a strip from column 1's centre to column 9's: columns 1-8 only (30 d), neither
        // taller column
        let strip = surface_heights(&p, 1.5 * d, 9.5 * d, d);
        assert!((strip.column_top_m - 30.0 * d).abs() < 1e-12, "{strip:?}");
    }
}
