//! The public API as the workspace will use it: spec errors, finite outputs, the cooling time
//! series of a homogeneous inelastic gas, the profiles of an elastic gas over a static floor,
//! and the virtual NMR signal.

use granhydro_sim::spec::{NmrSpec, SpecError};
use granhydro_sim::{SimSpec, Simulation, reference};

#[test]
fn specs_with_errors_are_rejected_with_the_field_named() {
    let base = "particles = 60\ngrain_diameter_mm = 1.84\nrestitution = 0.87\n\
        [container]\ntube_diameter_mm = 9.0\nwall_restitution = 0.9\n\
        [floor]\nwaveform = \"sine\"\nfrequency_hz = 50.0\ngamma = 15.0\nrestitution = 0.9\n\
        [run]\nwarmup_s = 1.0\nduration_s = 2.0\n";
    assert!(
        SimSpec::from_toml_str(base)
            .and_then(|s| s.validate())
            .is_ok()
    );
    let cases: [(&str, &str, &str); 12] = [
        ("restitution = 0.87", "restitution = -1.0", "restitution"),
        (
            "restitution = 0.9\n",
            "restitution = 1.01\n",
            "floor.restitution",
        ),
        ("gamma = 15.0", "gamma = inf", "floor.gamma"),
        ("duration_s = 2.0", "duration_s = 0.0", "run.duration_s"),
        ("particles = 60", "particles = 100000", "do not fit"),
        ("[run]", "[run]\nblocks = 1", "run.blocks"),
        ("[run]", "[run]\nspeed = 1", "speed"),
        // issue 31, item 9: bins are held up to the highest grain, so their width is bounded
        ("[run]", "[run]\nbin_width = 1e-12", "run.bin_width"),
        ("[run]", "[run]\nbin_width = 1e6", "in [0.01, 100]"),
        // issue 31, items 10 and 13: the drive and the grain in physical ranges, named
        ("gamma = 15.0", "gamma = 1e4", "floor.gamma"),
        (
            "frequency_hz = 50.0",
            "frequency_hz = 1e308",
            "floor.frequency_hz",
        ),
        (
            "grain_diameter_mm = 1.84",
            "grain_diameter_mm = 1e-320",
            "grain_diameter_mm",
        ),
    ];
    for (from, to, named) in cases {
        let mut text = base.replace(from, to);
        if named == "do not fit" {
            text = text.replace("[container]\n", "[container]\nlid_height_mm = 10.0\n");
        }
        let err = SimSpec::from_toml_str(&text)
            .and_then(|s| s.validate())
            .expect_err(&text);
        assert!(err.to_string().contains(named), "{named}: {err}");
    }
    // garbage input is an error, never a panic
    for junk in [
        "",
        "particles = ",
        "[[run]]",
        "particles = 1.5",
        "restitution = \"x\"",
    ] {
        assert!(matches!(
            SimSpec::from_toml_str(junk),
            Err(SpecError::Parse(_))
        ));
    }
}

#[test]
fn a_homogeneous_inelastic_gas_cools() {
    let mut spec = reference::elastic_cube(1000, 0.05, 0.0, 20.0, 2);
    spec.restitution = 0.9;
    spec.run.sample_interval = Some(0.5);
    let mut sim = Simulation::new(&spec).expect("valid spec");
    sim.run_to_end(None).expect("run");
    let r = sim.results().expect("measured");
    let t: Vec<f64> = r.series.iter().map(|p| p.temperature).collect();
    assert_eq!(r.series.len(), 41);
    assert!((t[0] - 1.0).abs() < 1e-12);
    assert!(
        t.windows(2).all(|w| w[1] < w[0]),
        "T(t) decreases monotonically"
    );
    // momentum stays zero
    let p = r.series.last().expect("points").momentum;
    assert!(p.iter().all(|x| x.abs() < 1e-9));
    // the energy lost equals the dissipation tallied
    let lost = r.series[0].kinetic_energy - r.series[40].kinetic_energy;
    let tallied = r.summary.dissipation.total * r.summary.measured_time;
    assert!((lost - tallied).abs() < 1e-9 * lost);
}

#[test]
fn an_elastic_gas_over_a_static_floor_is_isothermal() {
    // 150 grains in a 6 d tube at T0 = 3 m g d: the atmosphere is a few d high.
    let mut spec = reference::elastic_column(150, 6.0, 3.0, 4.0, 3);
    spec.run.warmup_s = Some(1.0);
    spec.run.bin_width = Some(1.0);
    let mut sim = Simulation::new(&spec).expect("valid spec");
    sim.run_to_end(None).expect("run");
    let r = sim.results().expect("measured");
    let p = r.profiles.clone().expect("profiles");
    // every well-populated bin has the time-averaged kinetic temperature within 4 σ or 5 %
    // (the instantaneous kinetic temperature fluctuates by several per cent at N = 150 as
    // energy moves between kinetic and potential)
    let start = r.summary.simulated_time - r.summary.measured_time;
    let window: Vec<f64> = r
        .series
        .iter()
        .filter(|p| p.time >= start)
        .map(|p| p.temperature)
        .collect();
    let mean = window.iter().sum::<f64>() / window.len() as f64;
    for k in 0..p.z.len() {
        if p.n[k] > 0.05 {
            let (t, e) = (p.t[k].expect("visited"), p.t_err[k].expect("blocks"));
            assert!(
                (t - mean).abs() < (4.0 * e).max(0.05 * mean),
                "z {}: T {t} ± {e} vs {mean}",
                p.z[k]
            );
        }
    }
    // the density falls with height
    let first = p.n.iter().position(|&n| n > 0.0).expect("grains");
    assert!(p.n[first + 1] > p.n[first + 4]);
}

#[test]
fn virtual_nmr_signal_is_normalized_and_matches_the_moments() {
    let mut spec = reference::study_bed(0.5, 1.0, 4);
    spec.nmr = Some(NmrSpec {
        interval_ms: None,
        q_max: Some(4.0),
        q_points: Some(9),
        slice_width: Some(1.0),
    });
    let mut sim = Simulation::new(&spec).expect("valid spec");
    sim.run_to_end(None).expect("run");
    let r = sim.results().expect("measured");
    let nmr = r.nmr.clone().expect("nmr");
    let units = r.units.expect("SI units");
    assert!((nmr.interval * units.time_s - 1.38e-3).abs() < 1e-12);
    assert_eq!(nmr.q.len(), 9);
    let mut windows = 0;
    for s in &nmr.slices {
        windows += s.windows;
        if s.windows == 0 {
            continue;
        }
        assert!((s.h_z_re[0] - 1.0).abs() < 1e-12 && s.h_z_im[0].abs() < 1e-12);
        // small q: Re h ≈ 1 − q² ⟨Δu²⟩/2
        let q = nmr.q[1];
        let curvature = 2.0 * (1.0 - s.h_z_re[1]) / (q * q);
        assert!((curvature - s.du2_z).abs() <= 0.05 * s.du2_z + 1e-12);
        assert!(
            s.h_x_re
                .iter()
                .chain(&s.h_z_re)
                .all(|h| h.is_finite() && h.abs() <= 1.0 + 1e-12)
        );
    }
    assert!(windows > 0);
    // the whole result serializes to JSON without NaN or infinity
    let json = serde_json::to_string(&r).expect("serializes");
    assert!(!json.contains("NaN") && !json.contains("inf"));
}
