//! T11 over threads beyond the drop window: on the committed 4 184-grain bed (large enough
//! to split into 2 and 3 ranges; the campaigns' ~800-grain quick beds never split), 1, 2 and
//! 3 threads give the same bits with a moving wall, a non-uniform body field, grains added and
//! removed mid-run, far-field sleeping, Hertz–Mindlin and Cundall–Strack. Every scene is
//! stepped here, step by step, and its [`StepStats`] say what was exercised: with 2 and 3
//! threads the memoryless scenes ran on that many ranges (and, but for the sleeping one, took
//! both the fused and the unfused step); the laws with per-contact history run on one range
//! whatever the pool (their history is advanced by one job), which is asserted rather than
//! assumed: for them the comparison shows that the pool size does not leak in, not a split.

use crate::common::{committed_bed, on_threads};
use dem_core::law::CundallStrackLaw;
use dem_core::law::HertzMindlinLaw;
use dem_core::prelude::*;
use dem_core::sleep::SleepParams;

/// What the steps exercised.
#[derive(Debug, Default, PartialEq)]
struct Exercised {
    fused: u64,
    unfused: u64,
    rebuilds: u64,
    max_ranges: usize,
}

impl Exercised {
    fn count(&mut self, s: &StepStats) {
        if s.fused {
            self.fused += 1;
        } else {
            self.unfused += 1;
        }
        self.rebuilds += u64::from(s.rebuilt);
        self.max_ranges = self.max_ranges.max(s.ranges);
    }
}

/// Steps `n` times, counting what each step exercised.
fn steps<L: ContactLaw>(w: &mut World<L>, n: u64, seen: &mut Exercised) {
    for _ in 0..n {
        let s = w.step().expect("the scene steps");
        seen.count(&s);
    }
}

/// Every bit of the state that the next step depends on, ids included.
fn state_bits<L: ContactLaw>(w: &World<L>) -> Vec<u64> {
    let p = w.particles();
    let fields = [&p.x, &p.y, &p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque];
    let mut bits: Vec<u64> = fields
        .iter()
        .flat_map(|v| v.iter().map(|x| x.to_bits()))
        .collect();
    bits.extend(p.id.iter().map(|&i| u64::from(i)));
    bits.extend(w.walls().iter().map(|wall| wall.point.x.to_bits()));
    bits.push(w.time().to_bits());
    bits
}

/// Runs `scene` on 1, 2 and 3 threads; asserts identical bits and returns what each
/// thread count exercised.
fn on_1_2_3(scene: impl Fn() -> (Vec<u64>, Exercised) + Sync) -> [Exercised; 3] {
    let (bits1, seen1) = on_threads(1, &scene);
    assert_eq!(seen1.max_ranges, 1, "one thread runs one range");
    let mut seen = [seen1, Exercised::default(), Exercised::default()];
    for threads in [2, 3] {
        let (bits, s) = on_threads(threads, &scene);
        assert!(
            bits == bits1,
            "state differs between 1 and {threads} threads"
        );
        seen[threads - 1] = s;
    }
    seen
}

/// The memoryless scenes split: `threads` ranges, both step paths.
fn assert_split(seen: &[Exercised; 3]) {
    for (k, s) in seen.iter().enumerate().skip(1) {
        let threads = k + 1;
        assert_eq!(s.max_ranges, threads, "{threads} threads: {s:?}");
        assert!(s.fused > 0 && s.unfused > 0, "{threads} threads: {s:?}");
    }
}

#[test]
fn a_moving_wall_is_bit_identical_for_1_2_and_3_threads() {
    let seen = on_1_2_3(|| {
        let mut w = committed_bed();
        let mut seen = Exercised::default();
        // the right wall (open box: floor, left, right) pushes in at 0.5 m/s: 1 mm in 2 ms,
        // twice the skin, so the wall itself triggers rebuilds
        w.set_wall_velocity(2, Vector2::new(-0.5, 0.0)).unwrap();
        steps(&mut w, 2000, &mut seen);
        (state_bits(&w), seen)
    });
    assert_split(&seen);
    assert!(seen[0].rebuilds >= 2, "{:?}", seen[0]);
}

#[test]
fn a_non_uniform_body_field_is_bit_identical_for_1_2_and_3_threads() {
    let seen = on_1_2_3(|| {
        let mut w = committed_bed();
        let mut seen = Exercised::default();
        let n = w.particles().len();
        // a field that differs from grain to grain and changes sign across the bed: a range
        // that read another range's slice would move the wrong grains
        let ax: Vec<f64> = (0..n).map(|i| 3.0 * ((i % 7) as f64 - 3.0)).collect();
        let ay: Vec<f64> = (0..n).map(|i| 20.0 * ((i % 5) as f64 / 4.0)).collect();
        w.set_body_acceleration(&ax, &ay).unwrap();
        steps(&mut w, 1500, &mut seen);
        (state_bits(&w), seen)
    });
    assert_split(&seen);
}

#[test]
fn grains_added_and_removed_mid_run_are_bit_identical_for_1_2_and_3_threads() {
    let seen = on_1_2_3(|| {
        let mut w = committed_bed();
        let mut seen = Exercised::default();
        steps(&mut w, 300, &mut seen);
        // remove every 37th grain, then rain a row of new ones onto the bed
        let removed = w.remove_particles(|i, _| i % 37 == 0).unwrap();
        assert!(removed > 100);
        let p = w.particles();
        let top = p.y.iter().copied().fold(f64::MIN, f64::max);
        let (r, m) = (p.radius[1], p.mass[1]);
        let (lo, hi) =
            p.x.iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        for k in 0..60 {
            let at = Vector2::new(lo + (hi - lo) * (k as f64 + 0.5) / 60.0, top + 4.0 * r);
            w.add_particle(ParticleSpec::at_rest(at, r, m, 0)).unwrap();
        }
        steps(&mut w, 700, &mut seen);
        w.remove_particles(|i, p| i % 53 == 0 && p.y[i] < top)
            .unwrap();
        steps(&mut w, 500, &mut seen);
        (state_bits(&w), seen)
    });
    assert_split(&seen);
}

#[test]
fn sleeping_is_bit_identical_for_1_2_and_3_threads() {
    let seen = on_1_2_3(|| {
        let mut w = committed_bed();
        let mut seen = Exercised::default();
        // a striker falls at 2 m/s from 2 mm above the bed while the settled bed falls
        // asleep (quiet time 0.2 ms); it lands after about 1 ms and wakes grains
        let p = w.particles();
        let (lo, hi) =
            p.x.iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let (r, m) = (2.0 * p.radius[1], 8.0 * p.mass[1]);
        let mid = 0.5 * (lo + hi);
        // the highest grain under the striker
        let local_top = (0..p.len())
            .filter(|&k| (p.x[k] - mid).abs() < r + p.radius[k])
            .map(|k| p.y[k])
            .fold(f64::MIN, f64::max);
        let striker = ParticleSpec {
            velocity: Vector2::new(0.0, -2.0),
            ..ParticleSpec::at_rest(
                Vector2::new(mid, local_top + p.max_radius() + r + 2e-3),
                r,
                m,
                2,
            )
        };
        let i = w.add_particle(striker).unwrap();
        let striker_id = w.particles().id[i];
        w.set_sleep(Some(SleepParams {
            quiet_time: 2e-4,
            check_interval: 5e-5,
            keep_awake: vec![striker_id],
            ..SleepParams::default()
        }))
        .unwrap();
        steps(&mut w, 800, &mut seen);
        let n = w.particles().len();
        let before: Vec<bool> = (0..n).map(|k| w.is_asleep(k)).collect();
        let asleep = before.iter().filter(|&&a| a).count();
        assert!(asleep > 1000, "the bed fell asleep ({asleep} of {n})");
        steps(&mut w, 1700, &mut seen);
        let woke = (0..n).filter(|&k| before[k] && !w.is_asleep(k)).count();
        assert!(woke > 0, "the strike woke grains");
        let mut bits = state_bits(&w);
        bits.extend((0..n).map(|k| u64::from(w.is_asleep(k))));
        (bits, seen)
    });
    for (k, s) in seen.iter().enumerate().skip(1) {
        assert_eq!(s.max_ranges, k + 1, "{s:?}");
    }
}

/// A law with per-contact history on `threads` threads: one range, same bits.
fn history_law_scene<L: ContactLaw + Clone + Sync>(law: L) {
    let seen = on_1_2_3(|| {
        let mut w = committed_bed().with_law(law.clone()).unwrap();
        let mut seen = Exercised::default();
        w.set_wall_velocity(2, Vector2::new(-0.5, 0.0)).unwrap();
        steps(&mut w, 1200, &mut seen);
        (state_bits(&w), seen)
    });
    for s in &seen {
        assert_eq!(s.max_ranges, 1, "a history law runs on one range: {s:?}");
    }
}

#[test]
fn hertz_mindlin_runs_on_one_range_and_is_bit_identical_for_1_2_and_3_threads() {
    history_law_scene(HertzMindlinLaw {
        youngs_modulus: 2e8,
        poisson_ratio: 0.3,
        restitution: 0.6,
        friction: 0.28,
    });
}

#[test]
fn cundall_strack_runs_on_one_range_and_is_bit_identical_for_1_2_and_3_threads() {
    history_law_scene(CundallStrackLaw::paper_with_spring());
}
