//! Reproducibility: the same seed gives the same trajectory, a run split into pieces equals the
//! run in one piece, and a checkpoint written to JSON and resumed continues bit for bit.

use granhydro_sim::spec::NmrSpec;
use granhydro_sim::{Checkpoint, SimSpec, Simulation, reference};

fn bed_with_nmr(seed: u64) -> SimSpec {
    let mut spec = reference::study_bed(0.2, 1.0, seed);
    spec.nmr = Some(NmrSpec {
        interval_ms: Some(1.38),
        q_max: Some(10.0),
        q_points: Some(11),
        slice_width: Some(1.0),
    });
    spec
}

/// Everything observable about a simulation, as JSON: the full checkpoint and the results.
fn fingerprint(sim: &Simulation) -> (String, String) {
    let checkpoint = sim.checkpoint().to_json().expect("serializes");
    let results = serde_json::to_string(&sim.results().expect("measured")).expect("serializes");
    (checkpoint, results)
}

#[test]
fn same_seed_same_trajectory_and_other_seed_differs() {
    let spec = bed_with_nmr(3);
    let run = |spec: &SimSpec| {
        let mut sim = Simulation::new(spec).expect("valid spec");
        sim.run_to_end(None).expect("run");
        fingerprint(&sim)
    };
    let a = run(&spec);
    let b = run(&spec);
    assert_eq!(a, b);
    let c = run(&bed_with_nmr(4));
    assert_ne!(a.0, c.0);
}

#[test]
fn split_runs_equal_one_run() {
    let spec = bed_with_nmr(5);
    let mut whole = Simulation::new(&spec).expect("valid spec");
    whole.run_for(60.0, None).expect("run");
    let mut pieces = Simulation::new(&spec).expect("valid spec");
    for _ in 0..6 {
        pieces.run_for(10.0, None).expect("run");
    }
    assert_eq!(whole.time(), pieces.time());
    assert_eq!(fingerprint(&whole), fingerprint(&pieces));
}

#[test]
fn resumed_checkpoint_continues_bit_for_bit() {
    for spec in [
        bed_with_nmr(6),
        reference::elastic_cube(500, 0.3, 1.0, 5.0, 6),
    ] {
        let mut original = Simulation::new(&spec).expect("valid spec");
        original.run_for(25.0, None).expect("run");
        let json = original.checkpoint().to_json().expect("serializes");
        let mut resumed =
            Simulation::from_checkpoint(Checkpoint::from_json(&json).expect("parses"))
                .expect("resumes");
        assert_eq!(resumed.checkpoint().to_json().expect("serializes"), json);
        original.run_for(30.0, None).expect("run");
        resumed.run_for(30.0, None).expect("run");
        let (a, b) = (original.grains(), resumed.grains());
        for (p, q) in a.iter().zip(&b) {
            for k in 0..3 {
                assert_eq!(p.position[k].to_bits(), q.position[k].to_bits());
                assert_eq!(p.velocity[k].to_bits(), q.velocity[k].to_bits());
            }
        }
        assert_eq!(fingerprint(&original), fingerprint(&resumed));
        assert!(original.event_counts().collisions > 1000);
    }
}

#[test]
fn damaged_checkpoints_are_rejected() {
    let sim = Simulation::new(&reference::elastic_cube(200, 0.2, 0.0, 1.0, 1)).expect("valid");
    let json = sim.checkpoint().to_json().expect("serializes");
    assert!(Checkpoint::from_json("{").is_err());
    let mut cp = Checkpoint::from_json(&json).expect("parses");
    cp.spec.particles = 201;
    let e = Simulation::from_checkpoint(cp).expect_err("rejected");
    assert!(e.to_string().contains("inconsistent"), "{e}");
    let mut cp = Checkpoint::from_json(&json).expect("parses");
    cp.format = 99;
    assert!(Simulation::from_checkpoint(cp).is_err());
}

/// Issue 31, item 11: a checkpoint whose time is absurd (1e300) or whose measuring window
/// starts after it is refused with a message, instead of a capacity overflow when the profiles
/// are finished.
#[test]
fn a_checkpoint_with_an_absurd_time_is_refused() {
    let mut sim = Simulation::new(&reference::study_bed(0.05, 0.1, 1)).expect("valid");
    sim.run_to_end(None).expect("runs");
    let json = sim.checkpoint().to_json().expect("serializes");
    let edit = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value = serde_json::from_str(&json).unwrap();
        f(&mut v);
        Checkpoint::from_json(&v.to_string()).expect("parses")
    };
    for bad in [1e300, -1.0] {
        let cp = edit(&|v| v["state"]["time"] = bad.into());
        let e = Simulation::from_checkpoint(cp).expect_err("rejected");
        assert!(e.to_string().contains("time"), "{bad}: {e}");
    }
    let cp = edit(&|v| v["observer"]["window"]["time"] = 1e9.into());
    let e = Simulation::from_checkpoint(cp).expect_err("rejected");
    assert!(e.to_string().contains("measuring window"), "{e}");
    // the untouched checkpoint resumes and its results are finite
    let resumed = Simulation::from_checkpoint(Checkpoint::from_json(&json).unwrap()).unwrap();
    assert!(resumed.results().is_ok());
}
