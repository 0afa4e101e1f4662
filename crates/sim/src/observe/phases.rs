//! Phase-resolved profiles of a vibrated bed: statistics in height × phase bins of the floor's
//! cycle, and from them the thermal temperature the hydrodynamic theory describes.
//!
//! A grain sampled at time t falls into phase bin j = ⌊P frac(t/T)⌋ of the floor's period
//! T = 2π/ω (phase 0: the floor at its mean height moving up, z_f = A sin ωt). Per height bin k
//! and phase bin j the sums give the density n(z, φ), the phase-locked mean velocity
//! u_z(z, φ) = ⟨v_z⟩_{z,φ}, ⟨v_z²⟩_{z,φ} and ⟨(v_x² + v_y²)/2⟩_{z,φ}. Per height, with N_j the
//! grain-samples of phase bin j (S1_j = Σ v_z, S2_j = Σ v_z² over them):
//!
//! - the all-phase T_z = m Σ_j S2_j / Σ_j N_j (what a fixed-height average over all phases
//!   sees, the observable of `Profiles::t_z`);
//! - the thermal T_z,th = m Σ_j [S2_j − S1_j²/N_j] / Σ_j N_j = m Σ_j N_j ⟨(v_z − u_z)²⟩_j / Σ_j N_j:
//!   the velocity variance about the phase-locked mean motion (the compression wave and the
//!   bed's rigid oscillation removed);
//! - the coherent part T_z − T_z,th = m Σ_j N_j u_z,j² / Σ_j N_j;
//! - T_x = m Σ_j Σ (v_x² + v_y²)/2 / Σ_j N_j (no horizontal mean flow to remove: it is zero
//!   by symmetry and in the data) and T_th = T_z,th/3 + 2 T_x/3, the isotropic thermal
//!   temperature of the theory (Huan et al., Phys. Rev. E 69, 041302 (2004), §IV.B, with the
//!   thermal T_z in place of the all-phase one).
//!
//! A phase bin averages u_z over its width, so the variation of u_z inside a bin counts as
//! thermal: for a sinusoidal u_z of amplitude U that is (U²/2)(1 − sinc²(π/P)) ≈ (π/P)²/3 of
//! the coherent part (0.8 % of it at the default P = 20).
//!
//! Error bars are block standard errors: each block's T_z,th about the run's u_z,j (so the
//! block values scatter about the same mean and not about their own noisy phase means). The
//! centre of mass per phase bin, z_cm(φ) = ⟨(1/N) Σ z_i⟩ over the samples of the bin, is kept
//! too (the bed's rigid oscillation).
//!
//! Units: heights in d, velocities in (g d)^{1/2}, temperatures in m g d, densities per d³.

use super::blocks::{BlockSums, entry, standard_error};
use serde::{Deserialize, Serialize};

/// Values kept per (height, phase) cell: grain-samples, Σ v_z, Σ v_z², Σ (v_x² + v_y²)/2.
const STRIDE: usize = 4;

/// Per-block sums in height × phase bins. A block's entries: the sampling instants of each of
/// the P phase bins (0 … P−1), the summed centre-of-mass height of each (P … 2P−1), then per
/// height bin k and phase bin j the four sums of cell (k, j) at 2P + 4 (k P + j).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseSums {
    bin_width: f64,
    z_base: f64,
    period: f64,
    phases: usize,
    sums: BlockSums,
}

/// One height bin's phase-averaged statistics (units as the module's).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThermalBin {
    /// The all-phase T_z.
    pub t_z: f64,
    /// The thermal T_z,th.
    pub t_z_th: f64,
    /// T_x.
    pub t_x: f64,
    /// T_th = T_z,th/3 + 2 T_x/3.
    pub t_th: f64,
    /// Block errors of T_z,th and T_th (`None` with too few blocks).
    pub t_z_th_err: Option<f64>,
    pub t_th_err: Option<f64>,
}

/// One (height, phase) cell of the phase table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseCell {
    /// Bin centre, d.
    pub z: f64,
    /// Phase-bin centre, in cycles of the floor's period (0 … 1).
    pub phase: f64,
    /// Number density in this phase bin, per d³, and its block error.
    pub n: f64,
    pub n_err: Option<f64>,
    /// u_z = ⟨v_z⟩, (g d)^{1/2}, and its block error (`None` without grains).
    pub u_z: Option<f64>,
    pub u_z_err: Option<f64>,
    /// ⟨v_z²⟩ − u_z² and ⟨(v_x² + v_y²)/2⟩ in the cell, m g d.
    pub t_z: Option<f64>,
    pub t_x: Option<f64>,
    /// Grain-samples in the cell.
    pub samples: f64,
}

/// The phase-resolved results: the table, the thermal temperatures per height bin (aligned
/// with `Profiles::z`: the same bins), the centre of mass per phase bin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhaseProfiles {
    /// Phase bins per period.
    pub phases: usize,
    /// The floor's period, in the simulation's time unit (d/g)^{1/2}.
    pub period: f64,
    /// Height-bin centres, d.
    pub z: Vec<f64>,
    /// Per height bin: the thermal decomposition (`None` without grains).
    pub thermal: Vec<Option<ThermalBin>>,
    /// Every (height, phase) cell, height-major.
    pub cells: Vec<PhaseCell>,
    /// Centre-of-mass height per phase bin, d, and its block error.
    pub center_of_mass: Vec<Option<f64>>,
    pub center_of_mass_err: Vec<Option<f64>>,
}

impl PhaseProfiles {
    /// The first harmonic of the centre of mass over the cycle: (amplitude in d, lag in
    /// radians behind the floor's displacement z_f = A sin ωt), from z_cm(φ_j) ≈ z̄ + R sin(2πφ
    /// − δ): with a = (2/P) Σ_j z_j cos 2πφ_j and b = (2/P) Σ_j z_j sin 2πφ_j at the bin centres,
    /// R = (a² + b²)^{1/2} / sinc(π/P) (a bin averages the sine over its width) and δ =
    /// atan2(−a, b) in (−π, π]. `None` unless every phase bin has samples.
    pub fn com_harmonic(&self) -> Option<(f64, f64)> {
        let p = self.phases as f64;
        let (mut a, mut b) = (0.0, 0.0);
        for (j, z) in self.center_of_mass.iter().enumerate() {
            let angle = std::f64::consts::TAU * (j as f64 + 0.5) / p;
            a += 2.0 / p * z.as_ref()? * angle.cos();
            b += 2.0 / p * z.as_ref()? * angle.sin();
        }
        let x = std::f64::consts::PI / p;
        let sinc = if self.phases > 1 { x.sin() / x } else { 1.0 };
        (self.phases > 2).then(|| (a.hypot(b) / sinc, (-a).atan2(b)))
    }
}

impl PhaseSums {
    /// Empty sums: height bins as `ProfileSums::new` makes them (edges at multiples of
    /// `bin_width`, the lowest containing `z_min`), `phases` phase bins of the floor's
    /// `period`, blocks of `block_duration` from `origin`.
    pub fn new(
        bin_width: f64,
        z_min: f64,
        period: f64,
        phases: usize,
        origin: f64,
        block_duration: f64,
    ) -> PhaseSums {
        PhaseSums {
            bin_width,
            z_base: (z_min / bin_width).floor() * bin_width,
            period,
            phases: phases.max(1),
            sums: BlockSums::new(origin, block_duration),
        }
    }

    /// The phase bin of time t.
    pub fn phase_bin(&self, t: f64) -> usize {
        let f = (t / self.period).rem_euclid(1.0);
        ((f * self.phases as f64) as usize).min(self.phases - 1)
    }

    /// Counts one sampling instant at time t with the grains' mean height `z_cm`.
    pub fn begin_sample(&mut self, t: f64, z_cm: f64) {
        let (j, p) = (self.phase_bin(t), self.phases);
        let slot = self.sums.slot(t, 2 * p);
        slot[j] += 1.0;
        slot[p + j] += z_cm;
    }

    /// Adds a grain at height z with velocity v, sampled at time t.
    pub fn add(&mut self, t: f64, z: f64, v: [f64; 3]) {
        let (j, p) = (self.phase_bin(t), self.phases);
        let Some(k) = super::height_bin(z, self.z_base, self.bin_width) else {
            return;
        };
        let base = 2 * p + STRIDE * (k * p + j);
        let slot = self.sums.slot(t, base + STRIDE);
        slot[base] += 1.0;
        slot[base + 1] += v[2];
        slot[base + 2] += v[2] * v[2];
        slot[base + 3] += 0.5 * (v[0] * v[0] + v[1] * v[1]);
    }

    /// Height bins with data.
    fn height_bins(&self) -> usize {
        self.sums.width().saturating_sub(2 * self.phases) / (STRIDE * self.phases)
    }

    /// The sum `i` (0 … 3) of cell (k, j) in `s`.
    fn at(&self, s: &[f64], k: usize, j: usize, i: usize) -> f64 {
        entry(s, 2 * self.phases + STRIDE * (k * self.phases + j) + i)
    }

    /// The results at time `now` over the cross-section `area` (d²).
    pub fn finish(&self, now: f64, area: f64) -> PhaseProfiles {
        let total = self.sums.totals();
        let blocks: Vec<&[f64]> = self.sums.complete_blocks(now).collect();
        let (bins, p) = (self.height_bins(), self.phases);
        let mut out = PhaseProfiles {
            phases: p,
            period: self.period,
            z: Vec::new(),
            thermal: Vec::new(),
            cells: Vec::new(),
            center_of_mass: Vec::new(),
            center_of_mass_err: Vec::new(),
        };
        for j in 0..p {
            let com = |s: &[f64]| (entry(s, j) > 0.0).then(|| entry(s, p + j) / entry(s, j));
            out.center_of_mass.push(com(&total));
            out.center_of_mass_err
                .push(standard_error(blocks.iter().map(|b| com(b))));
        }
        for k in 0..bins {
            out.z.push(self.z_base + (k as f64 + 0.5) * self.bin_width);
            let u: Vec<Option<f64>> = (0..p)
                .map(|j| {
                    let n = self.at(&total, k, j, 0);
                    (n > 0.0).then(|| self.at(&total, k, j, 1) / n)
                })
                .collect();
            out.thermal.push(self.thermal(&total, &blocks, k, &u));
            for (j, &uj) in u.iter().enumerate() {
                out.cells
                    .push(self.cell(&total, &blocks, (k, j), uj, area * self.bin_width));
            }
        }
        out
    }

    /// T_z,th (about the run's phase means `u`), T_z and T_x of height bin k in the sums `s`.
    fn decomposition(&self, s: &[f64], k: usize, u: &[Option<f64>]) -> Option<(f64, f64, f64)> {
        let (mut n, mut th, mut all, mut h) = (0.0, 0.0, 0.0, 0.0);
        for (j, uj) in u.iter().enumerate() {
            let (nj, s1, s2) = (
                self.at(s, k, j, 0),
                self.at(s, k, j, 1),
                self.at(s, k, j, 2),
            );
            let uj = uj.unwrap_or(0.0);
            n += nj;
            all += s2;
            th += s2 - 2.0 * uj * s1 + nj * uj * uj;
            h += self.at(s, k, j, 3);
        }
        (n > 0.0).then(|| (th / n, all / n, h / n))
    }

    /// The thermal decomposition of height bin k with its block errors.
    fn thermal(
        &self,
        total: &[f64],
        blocks: &[&[f64]],
        k: usize,
        u: &[Option<f64>],
    ) -> Option<ThermalBin> {
        let (t_z_th, t_z, t_x) = self.decomposition(total, k, u)?;
        let per_block: Vec<_> = blocks.iter().map(|b| self.decomposition(b, k, u)).collect();
        let th = |d: &(f64, f64, f64)| d.0 / 3.0 + 2.0 * d.2 / 3.0;
        Some(ThermalBin {
            t_z,
            t_z_th,
            t_x,
            t_th: t_z_th / 3.0 + 2.0 * t_x / 3.0,
            t_z_th_err: standard_error(per_block.iter().map(|d| d.map(|d| d.0))),
            t_th_err: standard_error(per_block.iter().map(|d| d.as_ref().map(th))),
        })
    }

    /// Cell (k, j) of the phase table; `u` its run mean u_z, `volume` the bin's (d³).
    fn cell(
        &self,
        total: &[f64],
        blocks: &[&[f64]],
        (k, j): (usize, usize),
        u: Option<f64>,
        volume: f64,
    ) -> PhaseCell {
        let n_of = |s: &[f64]| {
            let instants = entry(s, j);
            (instants > 0.0).then(|| self.at(s, k, j, 0) / (instants * volume))
        };
        let u_of = |s: &[f64]| {
            let n = self.at(s, k, j, 0);
            (n > 0.0).then(|| self.at(s, k, j, 1) / n)
        };
        let count = self.at(total, k, j, 0);
        let mean = |i: usize| (count > 0.0).then(|| self.at(total, k, j, i) / count);
        PhaseCell {
            z: self.z_base + (k as f64 + 0.5) * self.bin_width,
            phase: (j as f64 + 0.5) / self.phases as f64,
            n: n_of(total).unwrap_or(0.0),
            n_err: standard_error(blocks.iter().map(|b| n_of(b))),
            u_z: u,
            u_z_err: standard_error(blocks.iter().map(|b| u_of(b))),
            t_z: mean(2).zip(u).map(|(m2, u)| m2 - u * u),
            t_x: mean(3),
            samples: count,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic phase-locked signal with a known coherent part: in one height bin, v_z =
    /// U sin(2πφ) + a thermal part of variance σ² (a symmetric pair ±σ at every instant, so
    /// the sample variance is exact); v_x = v_y = s. The decomposition returns T_z = σ² +
    /// ⟨U² sin²⟩, T_z,th = σ², T_x = s², up to the discretization of sin over the phase bins,
    /// which is computed here independently.
    #[test]
    fn the_thermal_part_of_a_phase_locked_signal_is_its_variance() {
        let (period, phases, u0, sigma, s) = (2.0, 16, 1.5, 0.7, 0.4);
        let mut sums = PhaseSums::new(1.0, 0.0, period, phases, 0.0, 10.0);
        let steps = 20 * 16 * 16; // 20 periods of 16 samples per phase bin, 4 blocks of 10 time units
        let mut coherent = 0.0;
        for i in 0..steps {
            let t = (i as f64 + 0.5) * 40.0 / steps as f64;
            let u = u0 * (std::f64::consts::TAU * t / period).sin();
            sums.begin_sample(t, 0.5);
            for sign in [1.0, -1.0] {
                sums.add(t, 0.5, [s, s, u + sign * sigma]);
            }
            coherent += u * u;
        }
        coherent /= steps as f64;
        let r = sums.finish(40.0, 1.0);
        let th = r.thermal[0].unwrap();
        // within each phase bin the phase means scatter about u_j: that spread is thermal to
        // the decomposition too (it cannot see within a bin), so compute it independently
        let mut spread = 0.0;
        for j in 0..phases {
            let ts: Vec<f64> = (0..steps)
                .map(|i| (i as f64 + 0.5) * 40.0 / steps as f64)
                .filter(|&t| sums.phase_bin(t) == j)
                .collect();
            let us: Vec<f64> = ts
                .iter()
                .map(|t| u0 * (std::f64::consts::TAU * t / period).sin())
                .collect();
            let mean = us.iter().sum::<f64>() / us.len() as f64;
            spread += us.iter().map(|u| (u - mean).powi(2)).sum::<f64>();
        }
        spread /= steps as f64;
        assert!(
            (th.t_z - (sigma * sigma + coherent)).abs() < 1e-12,
            "{th:?}"
        );
        assert!(
            (th.t_z_th - (sigma * sigma + spread)).abs() < 1e-12,
            "{th:?}"
        );
        // what P bins miss of the coherent part: (U²/2) (1 − sinc²(π/P)), (π/P)²/3 of it, for
        // a continuous phase; m evenly spaced samples per bin see (1 − 1/m²) of a variation's
        // variance (the discrete variance of a linear ramp)
        let x = std::f64::consts::PI / phases as f64;
        let m = 16.0;
        let missed = 0.5 * u0 * u0 * (1.0 - (x.sin() / x).powi(2)) * (1.0 - 1.0 / (m * m));
        assert!(
            (spread - missed).abs() < 1e-3 * missed,
            "{spread} vs {missed}"
        );
        assert!((th.t_x - s * s).abs() < 1e-12);
        assert!((th.t_th - (th.t_z_th / 3.0 + 2.0 * s * s / 3.0)).abs() < 1e-12);
        // U²/2 of the coherent part, and every block sees the same thermal temperature
        assert!((coherent - 0.5 * u0 * u0).abs() < 1e-9, "{coherent}");
        assert!(th.t_z_th_err.unwrap() < 1e-12, "{th:?}");
        // the phase table: u_z follows the sine at the bin centres to the bin's averaging
        for c in &r.cells {
            let exact = u0 * (std::f64::consts::TAU * c.phase).sin();
            let bin_average = exact * (std::f64::consts::PI / phases as f64).sin()
                / (std::f64::consts::PI / phases as f64);
            assert!((c.u_z.unwrap() - bin_average).abs() < 2e-3, "{c:?}");
            assert!((c.n - 2.0 / 1.0).abs() < 1e-12, "{c:?}");
        }
        assert_eq!(r.center_of_mass, vec![Some(0.5); phases]);
    }

    /// A centre of mass z̄ + R sin(ωt − δ), sampled evenly: the harmonic returns R and δ.
    #[test]
    fn the_centre_of_mass_harmonic_gives_amplitude_and_lag() {
        let (period, phases, r, delta) = (1.0, 20, 0.077, 1.52);
        let mut sums = PhaseSums::new(1.0, 0.0, period, phases, 0.0, 100.0);
        let steps = 20 * 20 * 50;
        for i in 0..steps {
            let t = (i as f64 + 0.5) * 20.0 / steps as f64;
            let z = 3.0 + r * (std::f64::consts::TAU * t / period - delta).sin();
            sums.begin_sample(t, z);
            sums.add(t, 0.5, [0.0, 0.0, 0.0]);
        }
        let (amp, lag) = sums.finish(20.0, 1.0).com_harmonic().unwrap();
        assert!((amp / r - 1.0).abs() < 1e-3, "{amp}");
        assert!((lag - delta).abs() < 1e-6, "{lag}");
    }

    #[test]
    fn phase_bins_follow_the_floor_period() {
        let s = PhaseSums::new(0.5, 0.0, 0.02, 20, 0.0, 1.0);
        assert_eq!(s.phase_bin(0.0), 0);
        assert_eq!(s.phase_bin(0.0199999), 19);
        assert_eq!(s.phase_bin(0.021), 1);
        assert_eq!(s.phase_bin(1e6 + 0.0105), 10);
    }
}
