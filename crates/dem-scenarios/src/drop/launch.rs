//! `impl DropRun`: the launch of [physics §5.1](dem_core::physics) in its parts: the drop's
//! step on the bed, the checks of the bed, the launch point under the impact abscissa, and
//! the projectile placed a gap above the grains under it.

use dem_core::law::ContactLaw;
use dem_core::nalgebra::Vector2;
use dem_core::particles::{ParticleSpec, Particles};
use dem_core::world::{SimParams, World};

use super::config::{drop_key, DropConfig, MAX_PROFILE_BINS};
use super::record::DropRecord;
use super::{wall_extent, DropRun};
use crate::bed::run_for;
use crate::bed_metrics::{surface_heights, SurfaceHeights};
use crate::csv_stream::CsvStream;
use crate::error::ScenarioError;
use crate::grains::SPECIES_PROJECTILE;

/// Sets the drop's step on `bed` (its dt, integrator and guard, no drag, an impact speed the
/// guard plans for), forgets the preparation's largest overlap and relaxes the bed for
/// `config.relax_s` at the drop's law.
fn set_drop_step<L: ContactLaw>(
    bed: &mut World<L>,
    config: &DropConfig,
) -> Result<(), ScenarioError> {
    bed.set_params(SimParams {
        dt: config.dt_s,
        integrator: config.integrator,
        drag_rate: 0.0,
        time_step_guard: config.time_step_guard,
        // the guard plans for the projectile's impact (a linear law ignores it)
        max_impact_speed: bed
            .params()
            .max_impact_speed
            .max(config.v0_m_per_s.min(dem_core::world::MAX_IMPACT_SPEED)),
        ..*bed.params()
    })?;
    // the drop's own largest overlap: not the bed preparation's, which a snapshot carries
    bed.reset_max_overlap_ratio_seen();
    if config.relax_s > 0.0 {
        run_for(bed, config.relax_s)?;
    }
    Ok(())
}

/// |g| of a drop's gravity `g` (m/s²), which must point down −y.
fn downward_gravity(g: Vector2<f64>) -> Result<f64, ScenarioError> {
    if g.x != 0.0 {
        return Err(ScenarioError::invalid(
            "gravity.x",
            g.x,
            "0 for a drop (gravity along -y)",
        ));
    }
    if g.y >= 0.0 {
        return Err(ScenarioError::invalid(
            "gravity.y",
            g.y,
            "< 0 for a drop (gravity pointing down)",
        ));
    }
    Ok(-g.y)
}

/// The bed itself, before the projectile is placed in it: every grain's centre strictly
/// between the walls at x = `left` and `right` (m; a settled grain overlaps a wall slightly,
/// one beyond it is not in the box).
fn check_grains_between_walls(p: &Particles, left: f64, right: f64) -> Result<(), ScenarioError> {
    if let Some(i) = (0..p.len()).find(|&i| !(p.x[i] > left && p.x[i] < right)) {
        return Err(ScenarioError::invalid(
            "bed grain x",
            p.x[i],
            format!(
                "within the walls ({}, {}) m: grain {} (index {i}) is outside",
                dem_core::error::readable(left),
                dem_core::error::readable(right),
                p.id[i]
            ),
        ));
    }
    Ok(())
}

/// The impact abscissa (m): `config.impact_x_m`, or the middle between the walls; the
/// projectile of radius `rp` (m) must fit between them.
fn impact_abscissa(
    config: &DropConfig,
    left: f64,
    right: f64,
    rp: f64,
) -> Result<f64, ScenarioError> {
    let impact_x = config.impact_x_m.unwrap_or(0.5 * (left + right));
    if impact_x - rp <= left || impact_x + rp >= right {
        return Err(ScenarioError::invalid(
            drop_key("impact_x_m"),
            impact_x,
            format!(
                "({}, {}) m so that the projectile fits between the walls",
                dem_core::error::readable(left + rp),
                dem_core::error::readable(right - rp)
            ),
        ));
    }
    Ok(impact_x)
}

/// The surface heights under `impact_x` (m), over a strip of ±2 projectile diameters, after
/// two checks of the bed: its profile (bins of 0.1 d₁ up to the top grain) is bounded
/// before it is made, and no grain lies far above the surface (a stray grain would set the
/// launch height, or meet the projectile in flight).
fn surface_under(
    p: &Particles,
    impact_x: f64,
    config: &DropConfig,
) -> Result<SurfaceHeights, ScenarioError> {
    let d1 = (0..p.len())
        .map(|i| 2.0 * p.radius[i])
        .fold(f64::MAX, f64::min);
    let top = (0..p.len())
        .map(|i| p.y[i] + p.radius[i])
        .fold(0.0, f64::max);
    let bins = top / (0.1 * d1);
    if bins.is_nan() || bins > MAX_PROFILE_BINS {
        return Err(ScenarioError::invalid(
            "smallest grain diameter d1",
            d1,
            format!(
                ">= {} m for a bed {} m high (the surface profile has bins of 0.1 d1, at most {MAX_PROFILE_BINS:e})",
                dem_core::error::readable(top / (0.1 * MAX_PROFILE_BINS)),
                dem_core::error::readable(top)
            ),
        ));
    }
    let strip = 2.0 * config.projectile.diameter;
    let surface = surface_heights(p, impact_x - strip, impact_x + strip, d1);
    let d_max = (0..p.len()).map(|i| 2.0 * p.radius[i]).fold(0.0, f64::max);
    let ceiling = surface.column_top_m.max(surface.half_bulk_m) + 10.0 * d_max;
    if let Some(i) = (0..p.len()).find(|&i| p.y[i] - p.radius[i] > ceiling) {
        return Err(ScenarioError::invalid(
            "bed grain y",
            p.y[i],
            format!(
                "<= {} m (10 grain diameters above the bed's surface at {} m): grain {} \
                 (index {i}) is not part of a settled bed",
                dem_core::error::readable(ceiling),
                dem_core::error::readable(surface.half_bulk_m),
                p.id[i]
            ),
        ));
    }
    Ok(surface)
}

/// Adds the projectile (radius `rp`, m) above `impact_x` (m), `config.gap_m` above the
/// highest grain it would touch there, moving down at the speed that reaches v₀ after the
/// gap's free fall under gravity `g_mag` (m/s²); it gets the next free id. Returns its index.
fn place_projectile<L: ContactLaw>(
    bed: &mut World<L>,
    config: &DropConfig,
    impact_x: f64,
    rp: f64,
    g_mag: f64,
) -> Result<usize, ScenarioError> {
    let p = bed.particles();
    let touch_center = (0..p.len())
        .filter_map(|i| {
            let reach = rp + p.radius[i];
            let dx = p.x[i] - impact_x;
            (dx.abs() < reach).then(|| p.y[i] + (reach * reach - dx * dx).sqrt())
        })
        .fold(f64::MIN, f64::max);
    if touch_center == f64::MIN {
        return Err(ScenarioError::invalid(
            "bed",
            0.0,
            "grains under the impact point",
        ));
    }
    let launch_sq = config.v0_m_per_s.powi(2) - 2.0 * g_mag * config.gap_m;
    if launch_sq <= 0.0 {
        return Err(ScenarioError::invalid(
            drop_key("v0_m_per_s"),
            config.v0_m_per_s,
            format!(
                "> sqrt(2 g gap) = {:.4} m/s",
                (2.0 * g_mag * config.gap_m).sqrt()
            ),
        ));
    }
    let mut spec = ParticleSpec::at_rest(
        Vector2::new(impact_x, touch_center + config.gap_m),
        rp,
        config.projectile.mass,
        SPECIES_PROJECTILE,
    );
    spec.velocity.y = -launch_sq.sqrt();
    let projectile = bed.edit_particles(|p| p.push(spec))??;
    bed.edit_particles(|p| p.id[projectile] = p.id.iter().copied().max().unwrap_or(0) + 1)?;
    Ok(projectile)
}

/// An empty record, with a warning when the time series cannot sample at the requested
/// cadence (a whole number of steps).
fn empty_record(config: &DropConfig) -> DropRecord {
    let mut record = DropRecord::default();
    let cadence = config.actual_sample_interval_s();
    if cadence != config.sample_interval_s {
        record.warnings.push(format!(
            "the time series samples every {} step(s) of {} s, i.e. every {} s, not the requested {} ({} s); the spectrum uses the actual cadence",
            config.steps_per_sample(),
            dem_core::error::readable(config.dt_s),
            dem_core::error::readable(cadence),
            drop_key("sample_interval_s"),
            dem_core::error::readable(config.sample_interval_s),
        ));
    }
    record
}

impl<L: ContactLaw> DropRun<L> {
    /// Sets the drop's step and launches the projectile ([physics §5.1](dem_core::physics))
    /// on a checked bed.
    pub(super) fn launch(mut bed: World<L>, config: DropConfig) -> Result<Self, ScenarioError> {
        set_drop_step(&mut bed, &config)?;
        let g_mag = downward_gravity(bed.params().gravity)?;
        let (left, right) = wall_extent(&bed);
        check_grains_between_walls(bed.particles(), left, right)?;
        let rp = config.projectile.radius();
        let impact_x = impact_abscissa(&config, left, right, rp)?;
        let surface = surface_under(bed.particles(), impact_x, &config)?;
        let projectile = place_projectile(&mut bed, &config, impact_x, rp, g_mag)?;
        let ids = bed.particles().id.clone();
        let record = empty_record(&config);
        if let Some(mut sleep) = config.sleep.clone() {
            sleep.keep_awake.push(ids[projectile]);
            bed.set_sleep(Some(sleep))?;
        }
        Ok(Self {
            world: bed,
            config,
            projectile,
            ids,
            surface,
            impact_x,
            record,
            contact_step: None,
            wall_time_s: 0.0,
            steps_run: 0,
            sample_stream: CsvStream::new("the time series"),
            contact_stream: CsvStream::new("the projectile contacts"),
            force_stream: CsvStream::new("the force samples"),
        })
    }
}
