//! REPORT.md's test of the kinetic floor condition (`granhydro_integrator::floor`): the heat
//! input it predicts from the drive and the simulated state at the floor, against the heat
//! input the simulation measured.

use crate::bed::{Observable, SimBed};
use crate::fit::FloorCondition;
use crate::{Group, Report};
use serde_json::json;
use std::fmt::Write as _;

/// Every bed of the report's groups, once.
fn beds(report: &Report) -> impl Iterator<Item = &SimBed> {
    report.groups.iter().flat_map(|g: &Group| g.beds.iter())
}

/// The floor conditions the section tests.
const CONDITIONS: [FloorCondition; 2] = [FloorCondition::Kinetic, FloorCondition::SmallAmplitude];

/// The section.
pub fn section(md: &mut String, report: &Report) {
    let _ = writeln!(
        md,
        "## The floor condition: q0 from the drive\n\n\
         The heat input a sinusoidal floor (peak velocity V = Aω, restitution ε_w) gives a gas \
         that is Maxwellian and uncorrelated with the floor's phase at its floor \
         (`crates/integrator/src/floor.rs`: the phase-averaged collision integral, no \
         small-amplitude expansion — \"sine\" — and its second-order form in V, the dilute \
         theories' V² law less the floor's loss — \"small-amplitude\"), evaluated with the \
         simulated vertical state in the bin at the floor's mean surface (grain centres at z = \
         1/2): contact density n_c = p/T_z (the contact theorem, p the column mass) and T_z, \
         all-phase or thermal; as a ratio to the simulated q0* (the floor's power less its own \
         loss, per area).\n\n\
         | bed | Γ | V [(g d)^½] | ε_w | bin z [d] | T_z | q0* simulated | sine, all-phase T_z | ratio | sine, thermal T_z,th | ratio | small-amplitude, all-phase | ratio | small-amplitude, thermal | ratio |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for b in beds(report) {
        let predicted: Result<Vec<(&crate::bed::Bin, f64)>, String> = CONDITIONS
            .iter()
            .flat_map(|&k| [Observable::AllPhase, Observable::Thermal].map(|o| (o, k)))
            .map(|(o, k)| b.floor_condition(o, k))
            .collect();
        let predicted = match predicted {
            Ok(p) => p,
            Err(why) => {
                let _ = writeln!(md, "| {} | {why} |", b.name);
                continue;
            }
        };
        let q0 = b.floor.heat_input;
        let cells: String = predicted
            .iter()
            .map(|(_, q)| format!(" {q:.3} | {:.2} |", q / q0))
            .collect();
        let bin = predicted[0].0;
        let _ = writeln!(
            md,
            "| {} | {:.1} | {:.2} | {} | {:.2} | {:.2} | {q0:.3} |{cells}",
            b.name,
            b.gamma(),
            b.peak_floor_velocity(),
            b.floor_restitution,
            bin.z,
            bin.t_z,
        );
    }
    md.push('\n');
}

/// `floor_condition` of report.json: per bed the simulated and the predicted heat inputs.
pub fn json(report: &Report) -> Vec<serde_json::Value> {
    beds(report)
        .map(|b| {
            let at = |o, k| b.floor_condition(o, k).ok();
            let (all, th) = (
                at(Observable::AllPhase, FloorCondition::Kinetic),
                at(Observable::Thermal, FloorCondition::Kinetic),
            );
            let (small, small_th) = (
                at(Observable::AllPhase, FloorCondition::SmallAmplitude),
                at(Observable::Thermal, FloorCondition::SmallAmplitude),
            );
            json!({
                "bed": b.name,
                "simulated_heat_input": b.floor.heat_input,
                "bin_height": all.map(|x| x.0.z),
                "predicted_heat_input": all.map(|x| x.1),
                "predicted_heat_input_thermal": th.map(|x| x.1),
                "small_amplitude_heat_input": small.map(|x| x.1),
                "small_amplitude_heat_input_thermal": small_th.map(|x| x.1),
            })
        })
        .collect()
}
