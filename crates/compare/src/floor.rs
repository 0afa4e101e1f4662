//! REPORT.md's test of the kinetic floor condition (`granhydro_integrator::floor`): the heat
//! input it predicts from the drive and the simulated state at the floor, against the heat
//! input the simulation measured.

use crate::bed::{Observable, SimBed};
use crate::{Group, Report};
use serde_json::json;
use std::fmt::Write as _;

/// Every bed of the report's groups, once.
fn beds(report: &Report) -> impl Iterator<Item = &SimBed> {
    report.groups.iter().flat_map(|g: &Group| g.beds.iter())
}

/// The section.
pub fn section(md: &mut String, report: &Report) {
    let _ = writeln!(
        md,
        "## The floor condition: q0 from the drive\n\n\
         The heat input a sinusoidal floor (peak velocity V = Aω, restitution ε_w) gives a gas \
         that is Maxwellian and uncorrelated with the floor's phase at its floor \
         (`crates/integrator/src/floor.rs`: the phase-averaged collision integral, no \
         small-amplitude expansion), evaluated with the simulated vertical state in the bin at \
         the floor's mean surface (grain centres at z = 1/2): contact density n_c = p/T_z (the \
         contact theorem, p the column mass) and T_z, all-phase or thermal; against the \
         simulated q0* (the floor's power less its own loss, per area).\n\n\
         | bed | Γ | V [(g d)^½] | ε_w | bin z [d] | T_z | q0* simulated | predicted (all-phase T_z) | ratio | predicted (thermal T_z,th) | ratio |\n\
         |---|---|---|---|---|---|---|---|---|---|---|"
    );
    for b in beds(report) {
        let (Some((bin, all)), Some((_, th))) = (
            b.floor_condition(Observable::AllPhase),
            b.floor_condition(Observable::Thermal),
        ) else {
            let _ = writeln!(md, "| {} | no bin at the floor's mean surface |", b.name);
            continue;
        };
        let q = b.floor.heat_input;
        let _ = writeln!(
            md,
            "| {} | {:.1} | {:.2} | {} | {:.2} | {:.2} | {q:.3} | {all:.3} | {:.2} | {th:.3} | {:.2} |",
            b.name,
            b.gamma(),
            b.peak_floor_velocity(),
            b.floor_restitution,
            bin.z,
            bin.t_z,
            all / q,
            th / q
        );
    }
    md.push('\n');
}

/// `floor_condition` of report.json: per bed the simulated and the predicted heat inputs.
pub fn json(report: &Report) -> Vec<serde_json::Value> {
    beds(report)
        .map(|b| {
            let all = b.floor_condition(Observable::AllPhase);
            let th = b.floor_condition(Observable::Thermal);
            json!({
                "bed": b.name,
                "simulated_heat_input": b.floor.heat_input,
                "bin_height": all.map(|x| x.0.z),
                "predicted_heat_input": all.map(|x| x.1),
                "predicted_heat_input_thermal": th.map(|x| x.1),
            })
        })
        .collect()
}
