//! The side-wall sink of the model layer (docs/physics/sinks.md eq. (S5)) against the
//! simulation's measured wall loss per height (`wall.csv` of the committed runs in
//! examples/report/data, made by examples/report/simulate.sh).
//!
//! (S5) is evaluated on the simulated state of each height bin: its n, its horizontal
//! temperature T_x (the component the wall sees) and the Garzó–Dufty equation of state at the
//! simulation's ε = 0.87, for the study's tube (D = 9 mm / 1.84 mm) with the simulation's
//! ε_sw = 0.9. Units: d = m = g = 1 throughout (both files are written in them).

use granhydro_closures::{State, closure_by_name};
use granhydro_experiment::table::Table;
use granhydro_integrator::{SideWall, Sink};

/// (z, n, T_x, T_th) of profile.csv and (z, loss, loss_err) of wall.csv of a committed run, on
/// the bins both have.
fn bins(bed: &str) -> Vec<[f64; 6]> {
    let dir = format!("{}/examples/report/data/{bed}", env!("CARGO_MANIFEST_DIR"));
    let read = |name: &str, columns: &[&str]| {
        let path = format!("{dir}/{name}");
        let text = std::fs::read_to_string(&path).unwrap();
        Table::parse(&text, &path, columns, &[]).unwrap()
    };
    let profile = read("profile.csv", &["z", "n", "T_x", "T_th"]);
    let wall = read("wall.csv", &["z", "loss", "loss_err"]);
    let mut out = Vec::new();
    for r in 0..profile.rows() {
        let z = profile.get(r, "z");
        if let Some(w) = (0..wall.rows()).find(|&w| (wall.get(w, "z") - z).abs() < 1e-6) {
            out.push([
                z,
                profile.get(r, "n"),
                profile.get(r, "T_x"),
                profile.get(r, "T_th"),
                wall.get(w, "loss"),
                wall.get(w, "loss_err"),
            ]);
        }
    }
    out
}

/// measured / (S5) per bin with 1 ≤ z ≤ 8 d, with T = T_x (`horizontal`) or T_th.
fn ratios(bed: &str, horizontal: bool) -> Vec<(f64, f64, f64)> {
    let gd = closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
    let wall = SideWall::new(9.0 / 1.84, 0.9).unwrap();
    bins(bed)
        .into_iter()
        .filter(|b| (1.0..=8.0).contains(&b[0]))
        .map(|[z, n, tx, tth, loss, err]| {
            let t = if horizontal { tx } else { tth };
            let predicted = wall.loss(gd.as_ref(), State::new(n, t));
            (z, loss / predicted, err / predicted)
        })
        .collect()
}

#[test]
fn the_wall_loss_per_height_sums_to_the_measured_total() {
    // Σ_bins P_wall Δz A = the side wall's dissipation rate of summary.json (the same
    // collisions, binned), for every committed bed in a tube
    for bed in ["n20g15", "n45g15", "n60g15", "n80g15", "n60g18"] {
        let dir = format!("{}/examples/report/data/{bed}", env!("CARGO_MANIFEST_DIR"));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(format!("{dir}/summary.json")).unwrap())
                .unwrap();
        let total = summary["dissipation"]["side_wall"].as_f64().unwrap();
        let area = summary["bed"]["area"].as_f64().unwrap();
        let b = bins(bed);
        let width = b[1][0] - b[0][0];
        // wall.csv leaves out only bins without an error (fewer than two blocks with data)
        let binned: f64 = b.iter().map(|x| x[4]).sum::<f64>() * width * area;
        assert!(
            (binned / total - 1.0).abs() < 1e-3,
            "{bed}: binned {binned}, total {total}"
        );
    }
}

#[test]
fn side_wall_loss_per_height_against_the_simulation() {
    // The dilute bed (N20, φ ≤ 0.06): (S5) with the wall's temperature T_x holds to a few per
    // cent at every height from 1 to 8 d (measured 0.953–1.033, block errors ≈ 0.01).
    for (z, r, err) in ratios("n20g15", true) {
        assert!((r - 1.0).abs() < 0.05, "N20 at z = {z}: ratio {r} ± {err}");
    }
    // The study's dense beds: the wall takes 7–45 % more than (S5) with f(n) as the contact
    // factor (measured over 1–8 d: N45 1.09–1.23, N60 1.10–1.32, N80 1.07–1.45, block errors
    // ≤ 0.01); the excess is largest low in the bed, where it is densest.
    for bed in ["n45g15", "n60g15", "n80g15"] {
        let r = ratios(bed, true);
        for &(z, ratio, err) in &r {
            assert!(
                (1.0..1.5).contains(&ratio),
                "{bed} at z = {z}: ratio {ratio} ± {err}"
            );
        }
        let first = r.first().unwrap().1;
        let last = r.last().unwrap().1;
        assert!(first > last, "{bed}: the excess falls with height");
    }
    // With the one-temperature model's T_th instead of T_x the dilute bed's wall loss is
    // overestimated by a third to a half (T_x/T_th ≈ 0.75 there): what a second temperature
    // would buy.
    for (z, r, _) in ratios("n20g15", false) {
        assert!(r < 0.75, "N20 at z = {z}: ratio with T_th {r}");
    }
}

#[test]
fn the_models_wall_takes_the_simulated_share_of_the_heat_input() {
    // Solved from the simulated n_A* and q0* with the side wall, the model's wall loss
    // ∫ P_wall dz (Simpson on the dense output up to the resolved top) is the share of q0* the
    // simulated wall takes, side-wall dissipation / (total − floor): measured 28.4 / 28.1 %,
    // 24.4 / 22.9 %, 21.7 / 19.6 %, 26.6 / 24.8 % in N45, N60, N80, N60 Γ18 (Garzó–Dufty,
    // ε = 0.87), and 47.2 / 51.9 % in the dilute N20.
    let gd = closure_by_name("garzo-dufty", Some(0.87), None).unwrap();
    let wall = SideWall::new(9.0 / 1.84, 0.9).unwrap();
    let sinks = granhydro_integrator::Sinks::new(vec![Box::new(wall)]);
    for (bed, within) in [
        ("n45g15", 0.03),
        ("n60g15", 0.03),
        ("n80g15", 0.03),
        ("n60g18", 0.03),
        ("n20g15", 0.06),
    ] {
        let dir = format!("{}/examples/report/data/{bed}", env!("CARGO_MANIFEST_DIR"));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(format!("{dir}/summary.json")).unwrap())
                .unwrap();
        let get = |a: &str, b: &str| s[a][b].as_f64().unwrap();
        let (area_density, q0) = (
            get("bed", "weight") / get("bed", "area"),
            get("bed", "heat_input"),
        );
        let d = &s["dissipation"];
        let [side, total, floor] = ["side_wall", "total", "floor"].map(|k| d[k].as_f64().unwrap());
        let simulated = side / (total - floor);
        let bed_ = granhydro_integrator::Bed::new(
            area_density,
            granhydro_integrator::Drive::HeatInput(q0),
        )
        .unwrap();
        let options = granhydro_integrator::ProfileOptions::default();
        let p = bed_
            .solve_with_sinks(gd.as_ref(), &sinks, &options, None)
            .unwrap();
        let top = p.summary.resolved_top_height;
        let steps = 4000;
        let h = top / steps as f64;
        let loss = |z: f64| {
            let x = p.at_height(z).unwrap();
            wall.loss(gd.as_ref(), State::new(x.density, x.temperature))
        };
        let integral: f64 = (0..steps)
            .map(|k| {
                let z = k as f64 * h;
                h / 6.0 * (loss(z) + 4.0 * loss(z + 0.5 * h) + loss(z + h))
            })
            .sum();
        let model = integral / q0;
        assert!(
            (model - simulated).abs() < within,
            "{bed}: model {model}, simulated {simulated}"
        );
    }
}
