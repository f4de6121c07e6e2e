//! Far-field sleeping: a model reduction (off by default).
//!
//! A grain falls asleep when it and every grain it touches have stayed slow for a while; a
//! sleeping grain is frozen (not integrated, velocity zero) and the contacts between two
//! sleeping grains are not evaluated. It wakes as soon as an awake grain moving faster than
//! the wake speed touches it (checked every step, so an impactor meets a grain that wakes, it
//! does not pass through one). Everything is decided from the state in a fixed order, so a run
//! with sleeping is still deterministic and independent of the thread count.
//!
//! This changes the physics: in PC04's bed the far field is not static (the whole bed heaves
//! as the projectile intrudes), so sleeping must be shown equivalent
//! before it is used; `docs/performance.md` gives its measured speed-up and accuracy cost.

use serde::{Deserialize, Serialize};

use crate::contact_kernel::PairInput;
use crate::error::DemError;
use crate::particles::Particles;

/// When grains sleep and wake.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SleepParams {
    /// A grain is quiet while |v| and |ω|·R are below this, m/s.
    pub sleep_speed: f64,
    /// A grain falls asleep after it and every grain it touches stayed quiet this long, s.
    pub quiet_time: f64,
    /// A sleeping grain wakes when an awake grain touching it moves faster than this, m/s.
    pub wake_speed: f64,
    /// How often grains are considered for sleep, s.
    pub check_interval: f64,
    /// How often sleeping grains are woken, s: a grain touched by a fast one waits at most
    /// this long (meanwhile it pushes back like a wall; the contact is evaluated). Batching the
    /// wake-ups keeps the active pair set from changing every step.
    pub wake_interval: f64,
    /// Stable ids of particles that never sleep (e.g. the projectile).
    pub keep_awake: Vec<u32>,
}

impl Default for SleepParams {
    /// 1 mm/s to sleep, 5 mm/s to wake, 2 ms of quiet, checked every 0.1 ms, woken every
    /// 10 µs.
    fn default() -> Self {
        Self {
            sleep_speed: 1e-3,
            quiet_time: 2e-3,
            wake_speed: 5e-3,
            check_interval: 1e-4,
            wake_interval: 1e-5,
            keep_awake: Vec::new(),
        }
    }
}

impl SleepParams {
    /// Checks every field; errors name the field and the allowed range.
    pub fn validate(&self) -> Result<(), DemError> {
        for (field, value) in [
            ("sleep.sleep_speed", self.sleep_speed),
            ("sleep.quiet_time", self.quiet_time),
            ("sleep.wake_speed", self.wake_speed),
            ("sleep.check_interval", self.check_interval),
            ("sleep.wake_interval", self.wake_interval),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(DemError::InvalidParameter {
                    field,
                    value,
                    allowed: "finite and > 0",
                });
            }
        }
        Ok(())
    }
}

/// What a snapshot keeps of the sleep state: enough for a restored world to continue as the
/// saved one would (the active pairs and the frozen flags follow from it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SleepState {
    /// The sleeping parameters.
    pub params: SleepParams,
    /// Per particle: asleep.
    pub asleep: Vec<bool>,
    /// Per particle: how long it has been quiet, s.
    pub quiet_s: Vec<f64>,
    /// Time since the last sleep check, s.
    pub since_check_s: f64,
    /// Time since the last wake-up round, s.
    pub since_wake_s: f64,
}

impl SleepState {
    /// Checks the state against a store of `n` particles; errors name the field.
    pub fn validate(&self, n: usize) -> Result<(), DemError> {
        self.params.validate()?;
        for (field, len) in [
            ("sleep.asleep", self.asleep.len()),
            ("sleep.quiet_s", self.quiet_s.len()),
        ] {
            if len != n {
                return Err(DemError::InvalidParameter {
                    field,
                    value: len as f64,
                    allowed: "one entry per particle",
                });
            }
        }
        let times = [
            ("sleep.since_check_s", self.since_check_s),
            ("sleep.since_wake_s", self.since_wake_s),
        ];
        let quiet = self.quiet_s.iter().map(|&q| ("sleep.quiet_s", q));
        for (field, value) in times.into_iter().chain(quiet) {
            if !(value.is_finite() && value >= 0.0) {
                return Err(DemError::InvalidParameter {
                    field,
                    value,
                    allowed: "finite and >= 0 (seconds)",
                });
            }
        }
        Ok(())
    }
}

/// The sleep state of a world.
#[derive(Clone, Debug, Default)]
pub(crate) struct Sleep {
    pub params: SleepParams,
    /// Per particle: asleep.
    pub asleep: Vec<bool>,
    /// Per particle: frozen = fixed by the user or asleep (what the integrator honours).
    pub frozen: Vec<bool>,
    /// Per particle: never sleeps.
    pub keep_awake: Vec<bool>,
    /// Per particle: quiet time so far, s.
    pub quiet: Vec<f64>,
    /// Candidate pairs with at least one awake particle, with their constants.
    pub pairs: Vec<[u32; 2]>,
    pub reduced_mass: Vec<f64>,
    pub inv_min_radius: Vec<f64>,
    /// Active pairs with exactly one sleeping particle (indices into `pairs`).
    pub boundary: Vec<u32>,
    /// Neighbour-list version the active pairs were made from.
    pub list_version: u64,
    /// Bumped whenever the active pairs change.
    pub version: u64,
    /// Time since the last sleep check, s.
    pub since_check: f64,
    /// Time since the last wake-up check, s.
    pub since_wake: f64,
    /// Sleeping grains now.
    pub sleeping: usize,
    /// The per-particle state must be re-fitted to the store (set by edits).
    pub stale: bool,
    scratch_quiet: Vec<bool>,
    scratch_restless: Vec<bool>,
}

impl Sleep {
    pub fn new(params: SleepParams) -> Self {
        Self {
            params,
            stale: true,
            ..Self::default()
        }
    }

    /// What a snapshot keeps of it.
    pub fn state(&self) -> SleepState {
        SleepState {
            params: self.params.clone(),
            asleep: self.asleep.clone(),
            quiet_s: self.quiet.clone(),
            since_check_s: self.since_check,
            since_wake_s: self.since_wake,
        }
    }

    /// The sleep state a snapshot kept (validated by the caller with
    /// [`SleepState::validate`]); the frozen flags and the active pairs are derived at the
    /// next step.
    pub fn restore(state: SleepState) -> Self {
        Self {
            sleeping: state.asleep.iter().filter(|&&a| a).count(),
            asleep: state.asleep,
            quiet: state.quiet_s,
            since_check: state.since_check_s,
            since_wake: state.since_wake_s,
            list_version: u64::MAX,
            ..Self::new(state.params)
        }
    }

    /// Sizes the per-particle state for `p` (everyone awake when the count changed), if the
    /// store was edited since the last fit.
    pub fn fit(&mut self, p: &Particles) {
        let n = p.len();
        if !self.stale && self.asleep.len() == n {
            return;
        }
        self.stale = false;
        if self.asleep.len() != n {
            self.asleep = vec![false; n];
            self.quiet = vec![0.0; n];
            self.sleeping = 0;
            self.list_version = u64::MAX;
        }
        self.keep_awake.clear();
        self.keep_awake
            .extend(p.id.iter().map(|id| self.params.keep_awake.contains(id)));
        self.frozen.clear();
        self.frozen
            .extend(p.fixed.iter().zip(&self.asleep).map(|(&f, &s)| f || s));
    }

    /// The active pairs, rebuilt from the full list when it or the sleep state changed.
    pub fn refresh(&mut self, all: &PairInput<'_>, list_version: u64) {
        if self.list_version == list_version {
            return;
        }
        self.list_version = list_version;
        self.version += 1;
        self.pairs.clear();
        self.reduced_mass.clear();
        self.inv_min_radius.clear();
        self.boundary.clear();
        for (k, &[i, j]) in all.pairs.iter().enumerate() {
            let (si, sj) = (self.asleep[i as usize], self.asleep[j as usize]);
            if si && sj {
                continue;
            }
            if si != sj {
                self.boundary.push(self.pairs.len() as u32);
            }
            self.pairs.push([i, j]);
            self.reduced_mass.push(all.reduced_mass[k]);
            self.inv_min_radius.push(all.inv_min_radius[k]);
        }
    }

    /// The active pairs.
    pub fn pair_input(&self) -> PairInput<'_> {
        PairInput {
            pairs: &self.pairs,
            reduced_mass: &self.reduced_mass,
            inv_min_radius: &self.inv_min_radius,
        }
    }

    fn touching(p: &Particles, i: usize, j: usize) -> bool {
        let (dx, dy) = (p.x[i] - p.x[j], p.y[i] - p.y[j]);
        let s = p.radius[i] + p.radius[j];
        dx * dx + dy * dy < s * s
    }

    fn speed_sq(p: &Particles, i: usize) -> f64 {
        let w = p.omega[i] * p.radius[i];
        (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]).max(w * w)
    }

    /// After a step of `dt` seconds: every wake interval, wakes grains touched by fast awake
    /// ones and, every check interval, puts quiet grains to sleep. Returns whether anything
    /// changed (the active pairs must then be rebuilt).
    pub fn update(&mut self, p: &mut Particles, all: &PairInput<'_>, dt: f64) -> bool {
        let mut changed = false;
        let wake_sq = self.params.wake_speed * self.params.wake_speed;
        self.since_wake += dt;
        let wake_now = self.since_wake >= self.params.wake_interval;
        if wake_now {
            self.since_wake = 0.0;
        }
        for &b in self.boundary.iter().filter(|_| wake_now) {
            let [i, j] = self.pairs[b as usize];
            let (i, j) = (i as usize, j as usize);
            let (sleeper, other) = if self.asleep[i] { (i, j) } else { (j, i) };
            if self.asleep[sleeper] && Self::touching(p, i, j) && Self::speed_sq(p, other) > wake_sq
            {
                self.asleep[sleeper] = false;
                self.quiet[sleeper] = 0.0;
                self.sleeping -= 1;
                changed = true;
            }
        }
        self.since_check += dt;
        if self.since_check >= self.params.check_interval {
            let elapsed = self.since_check;
            self.since_check = 0.0;
            let sleep_sq = self.params.sleep_speed * self.params.sleep_speed;
            let n = p.len();
            let mut quiet_now = std::mem::take(&mut self.scratch_quiet);
            let mut restless = std::mem::take(&mut self.scratch_restless);
            quiet_now.clear();
            quiet_now.resize(n, false);
            restless.clear();
            restless.resize(n, false);
            for (i, (q, time)) in quiet_now.iter_mut().zip(&mut self.quiet).enumerate() {
                *q = self.asleep[i] || Self::speed_sq(p, i) < sleep_sq;
                *time = if *q { *time + elapsed } else { 0.0 };
            }
            // a grain with a touching neighbour that is not quiet may not sleep
            for &[i, j] in all.pairs {
                let (i, j) = (i as usize, j as usize);
                if (!quiet_now[i] || !quiet_now[j]) && Self::touching(p, i, j) {
                    restless[i] = true;
                    restless[j] = true;
                }
            }
            for (i, &unsettled) in restless.iter().enumerate() {
                if !self.asleep[i]
                    && !p.fixed[i]
                    && !self.keep_awake[i]
                    && !unsettled
                    && self.quiet[i] >= self.params.quiet_time
                {
                    self.asleep[i] = true;
                    self.sleeping += 1;
                    p.vx[i] = 0.0;
                    p.vy[i] = 0.0;
                    p.omega[i] = 0.0;
                    changed = true;
                }
            }
            self.scratch_quiet = quiet_now;
            self.scratch_restless = restless;
        }
        if changed {
            self.list_version = u64::MAX;
            for (f, (&fixed, &s)) in self.frozen.iter_mut().zip(p.fixed.iter().zip(&self.asleep)) {
                *f = fixed || s;
            }
        }
        changed
    }
}
