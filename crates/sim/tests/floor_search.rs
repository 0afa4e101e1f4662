//! The floor's contact search against brute force, and the bouncing ball's period-1 orbit.
//!
//! Brute force: the gap F(t) = z + v_z s − ½ g s² − z_f(t) − d/2 is evaluated on a fine grid
//! over two periods. A contact is *missed* if the grid finds F < 0 before the time returned (or
//! anywhere in the window when none is returned); it is *spurious* if the returned time is not
//! a closing contact (F ≈ 0 and F' < 0 there). The grid can miss a dip shallower than
//! M h²/8 (M = g + Aω², h the spacing), which the search may rightly find; such finds pass as
//! long as they are genuine contacts.

use granhydro_sim::dynamics::Dynamics;
use granhydro_sim::rng::Rng;
use granhydro_sim::walls::Floor;
use granhydro_sim::walls::Waveform;
use granhydro_sim::walls::floor::CONTACT_TOLERANCE;
use std::f64::consts::{PI, TAU};

/// Grid points per period of the brute-force scan.
const GRID_PER_PERIOD: usize = 1000;
/// Largest negative gap (d) that counts as round-off rather than penetration.
const ROUND_OFF: f64 = 1e-9;

fn floor(waveform: Waveform) -> Floor {
    Floor {
        waveform,
        restitution: 0.9,
        dynamics: Dynamics { gravity: 1.0 },
        contact_offset: 0.5,
    }
}

/// The study's floor in units d = g = 1: ω* = 4.3033, A* = Γ/ω*² for Γ = 15.
fn study(kind: fn(f64, f64) -> Waveform) -> Floor {
    let w = 4.3033;
    floor(kind(15.0 / (w * w), w))
}

/// One random trajectory checked against the grid; `after_contact` starts it at the floor moving
/// away, as right after a bounce. Returns whether a contact was found.
fn check_one(f: &Floor, rng: &mut Rng, after_contact: bool) -> bool {
    let period = f.waveform.period().expect("moving floor");
    let now = rng.uniform() * 50.0 * period;
    let (zf, vf) = f.waveform.motion(now);
    let (z, vz) = if after_contact {
        (zf + 0.5, vf + 6.0 * rng.uniform_open_zero())
    } else {
        loop {
            let z = 0.5 - f.waveform.amplitude() + 4.0 * rng.uniform();
            if z >= zf + 0.5 {
                break (z, -6.0 + 12.0 * rng.uniform());
            }
        }
    };
    let horizon = now + 2.0 * period;
    let found = f.next_contact(z, vz, now, Some(horizon)).expect("no stall");
    let steps = 2 * GRID_PER_PERIOD;
    let limit = found.unwrap_or(horizon);
    for k in 1..=steps {
        let t = now + (k as f64) * 2.0 * period / steps as f64;
        if t >= limit {
            break;
        }
        let (gap, _) = f.gap(z, vz, now, t);
        assert!(
            gap > -ROUND_OFF,
            "missed contact: F({t}) = {gap} before {found:?} (z {z}, v {vz}, now {now})"
        );
    }
    if let Some(t) = found {
        let (gap, rate) = f.gap(z, vz, now, t);
        assert!(t >= now && t <= horizon);
        assert!(
            gap <= CONTACT_TOLERANCE && gap > -ROUND_OFF && rate < 0.0,
            "spurious contact at {t}: F = {gap}, F' = {rate}"
        );
        if after_contact {
            assert!(t > now, "the contact just handled was found again");
        }
    }
    found.is_some()
}

fn sweep(f: &Floor, trajectories: usize, seed: u64) {
    let mut rng = Rng::new(seed);
    let mut found = 0;
    for k in 0..trajectories {
        if check_one(f, &mut rng, k % 2 == 1) {
            found += 1;
        }
    }
    println!("{trajectories} trajectories, {found} with a contact within two periods");
    // both outcomes must be exercised
    assert!(found > trajectories / 10 && found < trajectories);
}

#[test]
fn sine_floor_search_agrees_with_brute_force_on_100000_trajectories() {
    let f = study(|amplitude, angular_frequency| Waveform::Sine {
        amplitude,
        angular_frequency,
    });
    sweep(&f, 100_000, 1);
}

#[test]
fn sawtooth_and_triangle_searches_agree_with_brute_force() {
    let saw = study(|amplitude, angular_frequency| Waveform::Sawtooth {
        amplitude,
        angular_frequency,
    });
    sweep(&saw, 20_000, 2);
    let tri = study(|amplitude, angular_frequency| Waveform::Triangle {
        amplitude,
        angular_frequency,
    });
    sweep(&tri, 20_000, 3);
}

/// A ball on a sine plate in units g = ω = 1 (Γ = A), started 1 % off the period-1 orbit and
/// followed for 4000 bounces; returns (impact phase in [0, 2π), relative impact speed, period
/// between the last two impacts).
fn bouncing_ball(gamma: f64, restitution: f64) -> (f64, f64, f64) {
    let f = Floor {
        waveform: Waveform::Sine {
            amplitude: gamma,
            angular_frequency: 1.0,
        },
        restitution,
        dynamics: Dynamics { gravity: 1.0 },
        contact_offset: 0.5,
    };
    // on the orbit: impact at phase φ*, take-off at π g/ω
    let phase = (PI * (1.0 - restitution) / ((1.0 + restitution) * gamma)).acos();
    let mut t = 1.01 * phase;
    let (zf, _) = f.waveform.motion(t);
    let (mut z, mut vz) = (zf + 0.5, 1.01 * PI);
    let mut last = (0.0, 0.0, 0.0);
    let mut previous_impact = t;
    for _ in 0..4000 {
        let hit = f
            .next_contact(z, vz, t, None)
            .expect("no stall")
            .expect("falls back");
        let dynamics = f.dynamics;
        let s = hit - t;
        z += (vz - 0.5 * dynamics.gravity * s) * s;
        vz -= dynamics.gravity * s;
        let (_, plate) = f.waveform.motion(hit);
        let out = granhydro_sim::walls::bounce(vz, plate, restitution).expect("approaching");
        last = (hit.rem_euclid(TAU), plate - vz, hit - previous_impact);
        previous_impact = hit;
        vz = out.normal_velocity;
        t = hit;
    }
    last
}

#[test]
fn bouncing_ball_settles_on_the_period_one_orbit() {
    // cos φ = π(1 − ε_w)/((1 + ε_w)Γ), relative impact speed 2π/(1 + ε_w) (units g = ω = 1).
    for (gamma, eps, phase) in [
        (1.1, 0.5, 0.311099),
        (1.2, 0.5, 0.510164),
        (1.5, 0.5, 0.798012),
        (2.0, 0.3, 0.562708),
    ] {
        let (phi, speed, period) = bouncing_ball(gamma, eps);
        let expect_cos = PI * (1.0 - eps) / ((1.0 + eps) * gamma);
        println!(
            "Γ = {gamma}, ε_w = {eps}: φ = {phi:.9}, speed = {speed:.9}, period = {period:.12}"
        );
        assert!(
            (phi.cos() - expect_cos).abs() < 1e-9,
            "cos φ = {}",
            phi.cos()
        );
        assert!((phi - phase).abs() < 1e-6, "φ = {phi} vs {phase}");
        assert!((speed - TAU / (1.0 + eps)).abs() < 1e-8, "speed {speed}");
        assert!((period - TAU).abs() < 1e-9, "period {period}");
    }
    // the notes' value of the relative impact speed at ε_w = 0.5
    assert!((TAU / 1.5 - 4.188790).abs() < 1e-6);
}
