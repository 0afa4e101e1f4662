//! Conservation and overlaps. With every restitution 1 and a static floor, total energy
//! (kinetic + gravitational) is an invariant, so its drift measures the round-off of the event
//! loop; and in the overlap-checking mode no two grains, and no grain and wall, may overlap by
//! more than round-off at any collision.

use granhydro_sim::{SimSpec, Simulation, reference};

#[test]
fn energy_is_conserved_over_ten_million_collisions() {
    // A dense elastic column: 200 grains in a tube 2.5 d wide, so predictions are cheap. The
    // run goes on past the spec's schedule (samples keep coming every 1 ms of simulated time).
    let spec = reference::elastic_column(200, 2.5, 1.0, 10.0, 5);
    let mut sim = Simulation::new(&spec).expect("valid spec");
    let e0 = sim.energy();
    let mut worst: f64 = 0.0;
    while sim.event_counts().collisions < 10_000_000 {
        sim.run_for(10.0, None).expect("run");
        worst = worst.max(((sim.energy() - e0) / e0).abs());
    }
    let counts = sim.event_counts();
    println!(
        "{} collisions, {} events, t = {}, worst relative energy error {worst:e}",
        counts.collisions,
        counts.total,
        sim.time()
    );
    assert!(worst < 1e-10, "relative energy drift {worst:e}");
}

/// Runs (past the spec's schedule if need be) until `collisions` collisions and returns the
/// largest overlap the checks saw.
fn max_overlap(mut spec: SimSpec, collisions: u64) -> f64 {
    spec.run.check_overlaps = Some(true);
    let mut sim = Simulation::new(&spec).expect("valid spec");
    while sim.event_counts().collisions < collisions {
        sim.run_for(1.0, None).expect("run");
    }
    let m = sim.max_overlap().expect("overlap checks are on");
    println!(
        "{} collisions: largest overlap {m:e} d",
        sim.event_counts().collisions
    );
    m
}

#[test]
fn no_overlap_in_the_elastic_column() {
    let m = max_overlap(reference::elastic_column(200, 2.5, 1.0, 10.0, 6), 1_000_000);
    assert!(m < 1e-10, "overlap {m:e}");
}

#[test]
fn no_overlap_in_the_vibrated_bed() {
    let m = max_overlap(reference::study_bed(0.0, 10.0, 6), 1_000_000);
    assert!(m < 1e-10, "overlap {m:e}");
}

#[test]
fn no_overlap_in_a_dense_periodic_gas() {
    let m = max_overlap(reference::elastic_cube(500, 0.45, 0.0, 10.0, 6), 500_000);
    assert!(m < 1e-10, "overlap {m:e}");
}
