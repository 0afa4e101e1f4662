//! Initial conditions and the cell grid: non-overlapping lattice placement with a seeded choice of
//! sites and small seeded displacements, and Maxwell–Boltzmann velocities.

use crate::cells::{Axis, Boundary, Grid};
use crate::dynamics::Particle;
use crate::rng::Rng;
use crate::spec::{Config, Geometry, Side, SpecError};
use std::f64::consts::PI;

/// Lattice spacing of the bed's initial layers, d (leaves room for the displacements).
const BED_SPACING: f64 = 1.1;
/// Largest displacement of a bed grain from its site, per coordinate, d.
const BED_JITTER: f64 = 0.02;
/// Gap between the floor's highest position and the lowest grain, d.
const FLOOR_CLEARANCE: f64 = 0.1;

/// A lattice site and the largest displacement per coordinate that keeps every pair apart.
type Site = ([f64; 3], f64);

/// The cell grid of a configuration.
pub(super) fn grid(config: &Config) -> Grid {
    let n = config.particles as f64;
    match config.geometry {
        Geometry::Cube { width } => {
            let cap = ((8.0 * n).cbrt().floor() as usize).max(3);
            let a = Axis::new(0.0, width, 1.0, cap, Boundary::Periodic);
            Grid {
                axes: [a.clone(), a.clone(), a],
            }
        }
        Geometry::Bed {
            side,
            waveform,
            lid,
            ..
        } => {
            // at most about 8N + 1000 cells in all (wider cells for a very wide container)
            let budget = 8 * config.particles + 1000;
            let per_axis = ((budget as f64).sqrt() as usize).max(3);
            let (horizontal, area) = match side {
                Side::Tube { diameter, .. } => (
                    Axis::new(-0.5 * diameter, diameter, 1.0, per_axis, Boundary::Closed),
                    PI * diameter * diameter / 4.0,
                ),
                Side::Periodic { width } => (
                    Axis::new(0.0, width, 1.0, per_axis, Boundary::Periodic),
                    width * width,
                ),
            };
            let amplitude = waveform.amplitude();
            let bottom = -amplitude;
            let top = match lid {
                Some(l) => l.height,
                // rest height of the bed at packing 0.6, four times over, plus the stroke and
                // room for flights; grains above the top stay in the top cells
                None => {
                    let rest = n * PI / 6.0 / (0.6 * area);
                    bottom + 2.0 * amplitude + 1.0 + 4.0 * rest + 10.0
                }
            };
            let columns = horizontal.cells * horizontal.cells;
            let cap = (budget / columns).max(1);
            let vertical = Axis::new(bottom, top - bottom, 1.0, cap, Boundary::Closed);
            Grid {
                axes: [horizontal.clone(), horizontal, vertical],
            }
        }
    }
}

/// Sites of the periodic cube: a simple cubic lattice if one with spacing ≥ d holds N sites,
/// else a face-centred cubic one (nearest-neighbour distance ≥ d).
fn cube_sites(n: usize, width: f64) -> Option<Vec<Site>> {
    let k = (n as f64).cbrt().ceil() as usize;
    let k = if k.pow(3) < n { k + 1 } else { k };
    if width / k as f64 >= 1.0 {
        let a = width / k as f64;
        let jitter = 0.5 * (a - 1.0) / 3f64.sqrt();
        let mut sites = Vec::with_capacity(k.pow(3));
        for ix in 0..k {
            for iy in 0..k {
                for iz in 0..k {
                    let r = [ix, iy, iz].map(|i| (i as f64 + 0.5) * a);
                    sites.push((r, jitter));
                }
            }
        }
        return Some(sites);
    }
    let mut m = ((n as f64 / 4.0).cbrt().ceil() as usize).max(1);
    if 4 * m.pow(3) < n {
        m += 1;
    }
    let b = width / m as f64;
    let nearest = b / 2f64.sqrt();
    if nearest < 1.0 {
        return None;
    }
    let jitter = 0.5 * (nearest - 1.0) / 3f64.sqrt();
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    let mut sites = Vec::with_capacity(4 * m.pow(3));
    for ix in 0..m {
        for iy in 0..m {
            for iz in 0..m {
                for e in &basis {
                    let c = [ix, iy, iz];
                    let r = [0, 1, 2].map(|a| (c[a] as f64 + e[a] + 0.25) * b);
                    sites.push((r, jitter));
                }
            }
        }
    }
    Some(sites)
}

/// Horizontal sites of one bed layer, no more rings or rows than `n` grains need.
fn layer_sites(side: Side, n: usize) -> Vec<([f64; 2], f64)> {
    // a disc of radius r holds about π r²/s² sites of a square lattice with spacing s
    let needed = (n as f64 / PI).sqrt().ceil() as i64 + 2;
    match side {
        Side::Tube { diameter, .. } => {
            let radius = 0.5 * (diameter - 1.0);
            let k = ((radius / BED_SPACING).floor() as i64).min(needed);
            let mut sites = Vec::new();
            for ix in -k..=k {
                for iy in -k..=k {
                    let (x, y) = (ix as f64 * BED_SPACING, iy as f64 * BED_SPACING);
                    let r = (x * x + y * y).sqrt();
                    let room = (radius - r) / 2f64.sqrt();
                    if room >= 0.0 {
                        sites.push(([x, y], BED_JITTER.min(room)));
                    }
                }
            }
            sites
        }
        Side::Periodic { width } => {
            let k = ((width / BED_SPACING).floor() as usize).min(2 * needed as usize);
            let a = width / k as f64;
            let mut sites = Vec::new();
            for ix in 0..k {
                for iy in 0..k {
                    sites.push(([(ix as f64 + 0.5) * a, (iy as f64 + 0.5) * a], BED_JITTER));
                }
            }
            sites
        }
    }
}

/// At least N sites for the configuration, or why they do not exist.
fn sites(config: &Config) -> Result<Vec<Site>, SpecError> {
    let n = config.particles;
    let no_fit = |reason: String| SpecError::DoNotFit {
        particles: n,
        reason,
    };
    match config.geometry {
        Geometry::Cube { width } => cube_sites(n, width).ok_or_else(|| {
            no_fit(format!(
                "no lattice with spacing ≥ d holds them in a cube of width {width:.4} d"
            ))
        }),
        Geometry::Bed {
            side,
            waveform,
            lid,
            ..
        } => {
            let layer = layer_sites(side, n);
            let z0 = waveform.amplitude() + 0.5 + FLOOR_CLEARANCE;
            let layers = n.div_ceil(layer.len());
            let z_top = z0 + (layers - 1) as f64 * BED_SPACING;
            if let Some(l) = lid {
                if z_top + BED_JITTER > l.height - 0.5 {
                    return Err(no_fit(format!(
                        "{layers} layers of {} grains need a lid above {:.3} d",
                        layer.len(),
                        z_top + BED_JITTER + 0.5
                    )));
                }
            }
            let mut out = Vec::with_capacity(layers * layer.len());
            for j in 0..layers {
                let z = z0 + j as f64 * BED_SPACING;
                for &(xy, jitter) in &layer {
                    out.push(([xy[0], xy[1], z], jitter));
                }
            }
            Ok(out)
        }
    }
}

/// Checks that the grains can be placed (used by validation).
pub(crate) fn placement_capacity(config: &Config) -> Result<(), SpecError> {
    sites(config).map(|_| ())
}

/// Places the grains: N sites chosen at random (numbered in cell order), displaced at random within their room, with
/// Maxwell–Boltzmann velocities at the initial temperature T₀ (each component normal with
/// variance T₀/m). In the periodic cube the total momentum is removed and the kinetic energy
/// rescaled to exactly (3/2)(N − 1) T₀.
pub(super) fn place(
    config: &Config,
    grid: &Grid,
    rng: &mut Rng,
) -> Result<Vec<Particle>, SpecError> {
    let mut sites = sites(config)?;
    rng.shuffle(&mut sites);
    sites.truncate(config.particles);
    // number grains along the cells, so grains near in space are near in memory
    sites.sort_by_key(|(r, _)| grid.cell_of(*r));
    let t0 = config.run.initial_temperature;
    let mut particles: Vec<Particle> = sites
        .iter()
        .map(|&(r, jitter)| {
            let mut position = r.map(|x| x + jitter * (2.0 * rng.uniform() - 1.0));
            for (a, x) in position.iter_mut().enumerate() {
                if grid.axes[a].boundary == Boundary::Periodic {
                    *x = x.rem_euclid(grid.axes[a].length());
                }
            }
            Particle {
                position,
                velocity: [0; 3].map(|_| t0.sqrt() * rng.normal()),
                time: 0.0,
            }
        })
        .collect();
    if matches!(config.geometry, Geometry::Cube { .. }) && particles.len() > 1 {
        zero_momentum(&mut particles, t0);
    }
    Ok(particles)
}

/// Removes the mean velocity and rescales to kinetic energy (3/2)(N − 1) T₀ (equipartition over
/// the 3(N − 1) degrees of freedom left when the momentum is fixed).
fn zero_momentum(particles: &mut [Particle], t0: f64) {
    let n = particles.len() as f64;
    let mut mean = [0.0; 3];
    for p in particles.iter() {
        for (m, v) in mean.iter_mut().zip(&p.velocity) {
            *m += v / n;
        }
    }
    let mut ke = 0.0;
    for p in particles.iter_mut() {
        for (v, m) in p.velocity.iter_mut().zip(&mean) {
            *v -= m;
            ke += 0.5 * *v * *v;
        }
    }
    if ke > 0.0 {
        let scale = (1.5 * (n - 1.0) * t0 / ke).sqrt();
        for p in particles.iter_mut() {
            for v in p.velocity.iter_mut() {
                *v *= scale;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_sites_never_overlap() {
        for &(n, phi) in &[(1000usize, 0.3), (4000, 0.4), (2000, 0.5), (100, 0.45)] {
            let width = (n as f64 * PI / (6.0 * phi)).cbrt();
            let s = cube_sites(n, width).expect("fits");
            assert!(s.len() >= n);
            // nearest sites are at least 1 + 2√3·jitter apart
            let (r0, j) = s[0];
            let min = s[1..]
                .iter()
                .map(|(r, _)| {
                    let d: Vec<f64> = (0..3).map(|a| r[a] - r0[a]).collect();
                    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(
                min >= 1.0 + 2.0 * 3f64.sqrt() * j - 1e-12,
                "n {n} φ {phi}: {min}"
            );
        }
    }
}
