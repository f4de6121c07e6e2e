//! T5 (rest and bounce on the floor), T7 (projectile resting on one grain), T9 (sliding to
//! rolling), T10 (incline): single-grain tests against closed-form mechanics.

use crate::common::*;
use dem_core::prelude::*;

const G: f64 = 9.81;

fn one_disk(d: Disk, y: f64, vx: f64) -> Particles {
    let mut p = Particles::new();
    let mut s = ParticleSpec::at_rest(Vector2::new(0.05, y), d.radius, d.mass, 0);
    s.velocity.x = vx;
    p.push(s).unwrap();
    p
}

#[test]
fn t5_rest_on_floor() {
    let k = Pc04Law::paper().stiffness;
    for d in [SMALL, LARGE] {
        let mut w = World::new(
            one_disk(d, d.radius, 0.0),
            vec![Wall::floor(0.0)],
            Pc04Law::paper(),
            SimParams::default(),
        )
        .unwrap();
        w.run(50_000).unwrap();
        let overlap = d.radius - w.particles().y[0];
        let expected = d.mass * G / k;
        assert!(
            (overlap / expected - 1.0).abs() < 1e-4,
            "δ = {overlap:e}, mg/k = {expected:e}"
        );
    }
}

#[test]
fn t5_bounce_ratio() {
    for (d, e) in [(SMALL, 0.4908), (LARGE, 0.4025)] {
        let mut w = World::new(
            one_disk(d, d.radius + 0.01, 0.0),
            vec![Wall::floor(0.0)],
            Pc04Law::paper(),
            SimParams::default(),
        )
        .unwrap();
        let mut v_in = None;
        let mut v_out = None;
        let mut prev_v = 0.0;
        for _ in 0..200_000 {
            w.step().unwrap();
            let p = w.particles();
            let touching = p.y[0] < d.radius;
            if touching && v_in.is_none() {
                v_in = Some(-prev_v);
            }
            if !touching && v_in.is_some() {
                v_out = Some(p.vy[0]);
                break;
            }
            prev_v = p.vy[0];
        }
        let ratio = v_out.unwrap() / v_in.unwrap();
        assert!(
            (ratio / e - 1.0).abs() < 1e-2,
            "bounce ratio {ratio:.4} vs {e}"
        );
    }
}

/// T7: the projectile (M) rests on one small grain (m) on the floor. Newton's third law puts
/// the projectile's weight Mg on the grain–projectile contact and (M + m)g on the floor
/// contact; the two differ by mg, 0.15 % of either, so each contact's force is checked to a
/// small fraction of mg (a swapped or missing weight fails by the whole of it).
#[test]
fn t7_projectile_resting_on_one_grain() {
    let law = Pc04Law::paper();
    let k = law.stiffness;
    let (m, big_m) = (SMALL.mass, PROJECTILE.mass);
    let floor_overlap = (big_m + m) * G / k;
    let top_overlap = big_m * G / k;
    // PC04 numbers (spec T7): 98.7 µm and 98.9 µm
    assert!(
        (top_overlap / 98.7e-6 - 1.0).abs() < 1e-3 && (floor_overlap / 98.9e-6 - 1.0).abs() < 1e-3
    );
    let mut p = Particles::new();
    // start at rest at the equilibrium overlaps: a force assigned to the wrong body moves the
    // pair to another equilibrium and sets it oscillating about it (period ≈ 28 ms)
    let y_grain = SMALL.radius - floor_overlap;
    p.push(ParticleSpec::at_rest(
        Vector2::new(0.1, y_grain),
        SMALL.radius,
        m,
        0,
    ))
    .unwrap();
    let y_proj = y_grain + SMALL.radius + PROJECTILE.radius - top_overlap;
    p.push(ParticleSpec::at_rest(
        Vector2::new(0.1, y_proj),
        PROJECTILE.radius,
        big_m,
        2,
    ))
    .unwrap();
    let mut w = World::new(p, vec![Wall::floor(0.0)], law, SimParams::default()).unwrap();
    // overlaps averaged over 0.1 s (3.5 periods of the slow mode) after 0.1 s
    let (mut sum_top, mut sum_floor, mut n) = (0.0, 0.0, 0.0);
    for s in 0..200_000u64 {
        w.step().unwrap();
        if s >= 100_000 && s % 10 == 0 {
            let p = w.particles();
            sum_floor += SMALL.radius - p.y[0];
            sum_top += SMALL.radius + PROJECTILE.radius - (p.position(1) - p.position(0)).norm();
            n += 1.0;
        }
    }
    let (top, floor) = (sum_top / n, sum_floor / n);
    let weight_gap = m * G / k; // 0.15 µm
    assert!(
        (top - top_overlap).abs() < 0.02 * weight_gap,
        "projectile–grain overlap {top:e}, expected Mg/k = {top_overlap:e}"
    );
    assert!(
        (floor - floor_overlap).abs() < 0.02 * weight_gap,
        "grain–floor overlap {floor:e}, expected (M+m)g/k = {floor_overlap:e}"
    );
    // the forces as the kernel applies them, contact by contact
    let (mut on_wall, mut on_grain) = (f64::NAN, f64::NAN);
    let (mut wall_point, mut grain_point) = ([f64::NAN; 2], [f64::NAN; 2]);
    w.observe_contacts(&mut |c: &ContactRecord| match c.j {
        Body::Wall(_) => (on_wall, wall_point) = (c.force.normal, c.point),
        Body::Particle(_) => (on_grain, grain_point) = (c.force.normal, c.point),
    });
    // contact points at the middle of each overlap, on the vertical line of centres
    let p = w.particles();
    assert!((wall_point[0] - 0.1).abs() < 1e-12 && (wall_point[1] + 0.5 * floor).abs() < 1e-12);
    let mid = p.y[0] + SMALL.radius - 0.5 * top;
    assert!(
        (grain_point[0] - 0.1).abs() < 1e-12 && (grain_point[1] - mid).abs() < 1e-12,
        "{grain_point:?} vs y = {mid}"
    );
    assert!(
        (on_grain / (big_m * G) - 1.0).abs() < 0.02 * m / big_m,
        "grain–projectile normal force {on_grain:e} N, Mg = {:e} N",
        big_m * G
    );
    assert!(
        (on_wall / ((big_m + m) * G) - 1.0).abs() < 0.02 * m / big_m,
        "floor normal force {on_wall:e} N, (M+m)g = {:e} N",
        (big_m + m) * G
    );
    let p = w.particles();
    assert!(p.vy[0].abs() < 1e-6 && p.vy[1].abs() < 1e-6 && p.vx[1].abs() < 1e-9);
}

#[test]
fn t9_sliding_to_rolling() {
    let law = Pc04Law::paper();
    let v0 = 0.1;
    let y0 = SMALL.radius - SMALL.mass * G / law.stiffness;
    let mut w = World::new(
        one_disk(SMALL, y0, v0),
        vec![Wall::floor(0.0)],
        law,
        SimParams::default(),
    )
    .unwrap();
    let x0 = w.particles().x[0];
    let mut t_roll = None;
    let mut x_roll = 0.0;
    for _ in 0..30_000 {
        w.step().unwrap();
        let p = w.particles();
        let slip = p.vx[0] + SMALL.radius * p.omega[0];
        if t_roll.is_none() && slip.abs() < 1e-3 * v0 {
            t_roll = Some(w.time());
            x_roll = p.x[0] - x0;
        }
    }
    let t_expected = v0 / (3.0 * law.friction * G);
    let t = t_roll.expect("disk starts rolling");
    assert!(
        (t / t_expected - 1.0).abs() < 1e-2,
        "t_r = {t:e}, expected {t_expected:e}"
    );
    let v_final = w.particles().vx[0];
    assert!(
        (v_final / (2.0 / 3.0 * v0) - 1.0).abs() < 3e-3,
        "final v {v_final}"
    );
    let slide = v0 * t_expected - 0.5 * law.friction * G * t_expected * t_expected;
    assert!(
        (x_roll / slide - 1.0).abs() < 2e-2,
        "slide distance {x_roll:e} vs {slide:e}"
    );
}

fn incline(theta_deg: f64) -> (f64, f64) {
    let law = Pc04Law::paper();
    let th = theta_deg.to_radians();
    let gravity = Vector2::new(G * th.sin(), -G * th.cos());
    let y0 = SMALL.radius - SMALL.mass * G * th.cos() / law.stiffness;
    let params = SimParams {
        gravity,
        ..SimParams::default()
    };
    let mut w = World::new(
        one_disk(SMALL, y0, 0.0),
        vec![Wall::floor(0.0)],
        law,
        params,
    )
    .unwrap();
    w.run(10_000).unwrap();
    let (t1, v1) = (w.time(), w.particles().vx[0]);
    w.run(40_000).unwrap();
    let p = w.particles();
    let slip = p.vx[0] + SMALL.radius * p.omega[0];
    ((p.vx[0] - v1) / (w.time() - t1), slip)
}

#[test]
fn t10_incline_rolling_and_sliding() {
    let (a30, slip30) = incline(30.0);
    let expected = 2.0 / 3.0 * G * 0.5;
    assert!(
        (a30 / expected - 1.0).abs() < 5e-3,
        "a(30°) = {a30}, expected {expected}"
    );
    let creep = G * 0.5 / (3.0 * 8.0e3);
    assert!(
        (slip30 / creep - 1.0).abs() < 5e-2,
        "creep slip {slip30:e} vs {creep:e}"
    );
    let (a50, _) = incline(50.0);
    let th = 50f64.to_radians();
    let expected = G * (th.sin() - 0.28 * th.cos());
    assert!(
        (a50 / expected - 1.0).abs() < 5e-3,
        "a(50°) = {a50}, expected {expected}"
    );
}

/// Global drag (a preparation aid): a free spinning disk without gravity slows as
/// v, ω ∝ e^{−γt}, translation and rotation alike.
#[test]
fn drag_decays_velocity_and_spin_exponentially() {
    let rate = 20.0;
    let mut p = Particles::new();
    let mut s = ParticleSpec::at_rest(Vector2::new(0.05, 0.05), SMALL.radius, SMALL.mass, 0);
    s.velocity = Vector2::new(0.3, -0.2);
    s.angular_velocity = 50.0;
    p.push(s).unwrap();
    let mut w = World::new(
        p,
        vec![],
        Pc04Law::paper(),
        SimParams {
            drag_rate: rate,
            ..params_no_gravity(1e-6)
        },
    )
    .unwrap();
    w.run(50_000).unwrap();
    let decay = (-rate * w.time()).exp(); // 0.368
    let p = w.particles();
    for (got, start) in [(p.vx[0], 0.3), (p.vy[0], -0.2), (p.omega[0], 50.0)] {
        assert!(
            (got / (start * decay) - 1.0).abs() < 1e-4,
            "{got} vs {}",
            start * decay
        );
    }
}
