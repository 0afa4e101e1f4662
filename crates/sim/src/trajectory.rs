//! Snapshots of the grains in the extended XYZ format, which OVITO, VMD (through its molfile
//! plugin) and ASE read directly.
//!
//! A frame is N + 2 lines: the number of grains N; a comment line of `key=value` pairs —
//! `Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1` (the per-grain columns), `Time` (s for
//! the vibrated bed, the simulation's unit for the cube), `floor_height` (the floor's height
//! z_f(t) above its mean surface, d; bed only), `Lattice` and `pbc` (the periodic cube: its
//! edge on the diagonal, periodic in all three directions; the bed: `tube_diameter` for a tube
//! centred on the z axis, `box_width` for a box with periodic sides) and the units; then one line per grain: `G x y z v_x v_y v_z r`, positions in grain
//! diameters d (z above the floor's mean surface), velocities in (g d)^{1/2} (the cube: in its
//! thermal unit), the radius 1/2. Numbers are written with 9 significant digits.

use crate::Simulation;
use crate::spec::{Geometry, Side};
use std::fmt::Write as _;

/// Bytes of one grain's line, at most (for size bounds: sign, digits, exponent per number).
pub const BYTES_PER_GRAIN: usize = 8 * 17;

/// The frame of the simulation's current state.
pub fn xyz_frame(sim: &Simulation) -> String {
    let config = sim.config();
    let t = sim.time();
    let grains = sim.grains();
    let mut out = String::with_capacity(grains.len() * BYTES_PER_GRAIN + 256);
    let _ = writeln!(out, "{}", grains.len());
    out.push_str("Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1");
    match &config.geometry {
        Geometry::Bed { waveform, side, .. } => {
            let seconds = config.units.map_or(t, |u| t * u.time_s);
            let _ = write!(
                out,
                " Time={seconds:.9e} time_unit=s floor_height={:.9e}",
                waveform.motion(t).0
            );
            match side {
                Side::Periodic { width } => {
                    let _ = write!(out, " pbc=\"T T F\" box_width={width:.9e}");
                }
                Side::Tube { diameter, .. } => {
                    let _ = write!(out, " pbc=\"F F F\" tube_diameter={diameter:.9e}");
                }
            }
        }
        Geometry::Cube { width } => {
            let _ = write!(
                out,
                " Time={t:.9e} Lattice=\"{width:.9e} 0 0 0 {width:.9e} 0 0 0 {width:.9e}\" \
                 pbc=\"T T T\""
            );
        }
    }
    out.push_str(" length_unit=d velocity_unit=\"(g d)^(1/2)\"\n");
    for g in &grains {
        let [x, y, z] = g.position;
        let [vx, vy, vz] = g.velocity;
        let _ = writeln!(
            out,
            "G {x:.8e} {y:.8e} {z:.8e} {vx:.8e} {vy:.8e} {vz:.8e} 0.5"
        );
    }
    out
}
