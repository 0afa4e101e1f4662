//! Virtual PFG NMR: for grains that start a window of length Δt in a height slice, the
//! displacements Δu along z and along a horizontal axis, reduced to the signal
//! h(q, z) = ⟨e^{i q Δu}⟩ on a grid of q (Huan et al., Phys. Rev. E 69, 041302 (2004), Eq. (1),
//! normalized per grain so that h(0, z) = 1; the study's un-normalized signal is
//! h · n(z)). Its curvature at q = 0 gives Δu_rms (their Eq. (3)); the exact mean squared
//! displacement is reported beside it for checking that chain.
//!
//! Windows are consecutive: a snapshot of all unwrapped positions every Δt closes one window and
//! opens the next. Horizontal displacements pool x and y (two per grain and window).

use super::blocks::{BlockSums, entry, standard_error};
use serde::{Deserialize, Serialize};

/// Per-slice layout: grain-windows, Σ Δz², Σ Δx² (x and y), then Re/Im sums for z and x per q.
const HEADER: usize = 3;

/// Running NMR sums.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NmrSums {
    interval: f64,
    q_step: f64,
    q_points: usize,
    slice_width: f64,
    z_base: f64,
    /// Unwrapped positions at the last snapshot.
    snapshot: Option<Vec<[f64; 3]>>,
    sums: BlockSums,
}

/// The signal of one start slice.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NmrSlice {
    /// Lower edge of the start slice, d.
    pub z_low: f64,
    /// Upper edge, d.
    pub z_high: f64,
    /// Grain-windows that started in the slice.
    pub windows: u64,
    /// Re h for displacements along z, per q.
    pub h_z_re: Vec<f64>,
    /// Im h along z.
    pub h_z_im: Vec<f64>,
    /// Block standard error of Re h along z.
    pub h_z_err: Vec<Option<f64>>,
    /// Re h for horizontal displacements.
    pub h_x_re: Vec<f64>,
    /// Im h, horizontal.
    pub h_x_im: Vec<f64>,
    /// Block standard error of Re h, horizontal.
    pub h_x_err: Vec<Option<f64>>,
    /// Mean squared displacement ⟨Δz²⟩, d².
    pub du2_z: f64,
    /// Mean squared horizontal displacement per component, d².
    pub du2_x: f64,
}

/// Virtual NMR output; q in rad per d, Δt in internal time units.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NmrSignal {
    /// Window Δt.
    pub interval: f64,
    /// Wavenumbers q_k = k q_max/(points − 1).
    pub q: Vec<f64>,
    /// Start slices from the bottom up.
    pub slices: Vec<NmrSlice>,
}

impl NmrSums {
    /// Empty sums; slice edges are multiples of `slice_width`, the lowest containing `z_min`.
    pub fn new(
        config: &crate::spec::NmrConfig,
        z_min: f64,
        origin: f64,
        block_duration: f64,
    ) -> NmrSums {
        NmrSums {
            interval: config.interval,
            q_step: config.q_max / (config.q_points - 1) as f64,
            q_points: config.q_points,
            slice_width: config.slice_width,
            z_base: (z_min / config.slice_width).floor() * config.slice_width,
            snapshot: None,
            sums: BlockSums::new(origin, block_duration),
        }
    }

    fn stride(&self) -> usize {
        HEADER + 4 * self.q_points
    }

    /// Takes a snapshot of unwrapped positions at time t: closes the running window (if any)
    /// and opens the next.
    pub fn snapshot(&mut self, t: f64, positions: Vec<[f64; 3]>) {
        if let Some(start) = self.snapshot.take() {
            let stride = self.stride();
            let (q_step, q_points) = (self.q_step, self.q_points);
            for (r0, r1) in start.iter().zip(&positions) {
                let Some(k) = super::height_bin(r0[2], self.z_base, self.slice_width) else {
                    continue;
                };
                let slot = self.sums.slot(t, stride * (k + 1));
                let s = &mut slot[stride * k..stride * (k + 1)];
                let d = [r1[0] - r0[0], r1[1] - r0[1], r1[2] - r0[2]];
                s[0] += 1.0;
                s[1] += d[2] * d[2];
                s[2] += d[0] * d[0] + d[1] * d[1];
                accumulate_phases(&mut s[HEADER..HEADER + 2 * q_points], q_step, d[2]);
                let x = &mut s[HEADER + 2 * q_points..];
                accumulate_phases(x, q_step, d[0]);
                accumulate_phases(x, q_step, d[1]);
            }
        }
        self.snapshot = Some(positions);
    }

    /// The signal at time `now`.
    pub fn finish(&self, now: f64) -> NmrSignal {
        let stride = self.stride();
        let q = self.q_points;
        let total = self.sums.totals();
        let blocks: Vec<&[f64]> = self.sums.complete_blocks(now).collect();
        let slices = (0..total.len() / stride)
            .map(|k| {
                let at = |s: &[f64], j: usize| entry(s, stride * k + j);
                let w = at(&total, 0);
                let w_x = 2.0 * w;
                let mean = |j: usize, per: f64| if per > 0.0 { at(&total, j) / per } else { 0.0 };
                let err = |j: usize, factor: f64| {
                    standard_error(blocks.iter().map(|b| {
                        let c = factor * at(b, 0);
                        (c > 0.0).then(|| at(b, j) / c)
                    }))
                };
                let re_z = HEADER;
                let re_x = HEADER + 2 * q;
                NmrSlice {
                    z_low: self.z_base + k as f64 * self.slice_width,
                    z_high: self.z_base + (k + 1) as f64 * self.slice_width,
                    windows: w as u64,
                    h_z_re: (0..q).map(|i| mean(re_z + 2 * i, w)).collect(),
                    h_z_im: (0..q).map(|i| mean(re_z + 2 * i + 1, w)).collect(),
                    h_z_err: (0..q).map(|i| err(re_z + 2 * i, 1.0)).collect(),
                    h_x_re: (0..q).map(|i| mean(re_x + 2 * i, w_x)).collect(),
                    h_x_im: (0..q).map(|i| mean(re_x + 2 * i + 1, w_x)).collect(),
                    h_x_err: (0..q).map(|i| err(re_x + 2 * i, 2.0)).collect(),
                    du2_z: mean(1, w),
                    du2_x: mean(2, w_x),
                }
            })
            .collect();
        NmrSignal {
            interval: self.interval,
            q: (0..q).map(|i| i as f64 * self.q_step).collect(),
            slices,
        }
    }
}

/// Adds cos(q_k u) and sin(q_k u) for q_k = k Δq, k = 0 … (pairs in `out`), by repeated rotation
/// e^{i q_{k+1} u} = e^{i q_k u} e^{i Δq u} (one sine and cosine per displacement; rounding grows
/// like k times the machine epsilon).
fn accumulate_phases(out: &mut [f64], q_step: f64, u: f64) {
    let (s1, c1) = (q_step * u).sin_cos();
    let (mut c, mut s) = (1.0, 0.0);
    for pair in out.chunks_exact_mut(2) {
        pair[0] += c;
        pair[1] += s;
        (c, s) = (c * c1 - s * s1, s * c1 + c * s1);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::NmrConfig;

    #[test]
    fn signal_of_known_displacements() {
        let cfg = NmrConfig {
            interval: 0.1,
            q_max: 4.0,
            q_points: 5,
            slice_width: 1.0,
        };
        let mut s = NmrSums::new(&cfg, 0.0, 0.0, 10.0);
        s.snapshot(0.0, vec![[0.0, 0.0, 0.5], [0.0, 0.0, 0.7]]);
        s.snapshot(0.1, vec![[0.3, -0.3, 0.6], [0.0, 0.0, 0.4]]);
        let out = s.finish(0.1);
        assert_eq!(out.q, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        let sl = &out.slices[0];
        assert_eq!(sl.windows, 2);
        for (i, &q) in out.q.iter().enumerate() {
            let expect_z = 0.5 * ((q * 0.1f64).cos() + (q * -0.3f64).cos());
            assert!((sl.h_z_re[i] - expect_z).abs() < 1e-14);
            let expect_im = 0.5 * ((q * 0.1f64).sin() + (q * -0.3f64).sin());
            assert!((sl.h_z_im[i] - expect_im).abs() < 1e-14);
            let expect_x = 0.25 * (2.0 * (q * 0.3f64).cos() + 2.0);
            assert!((sl.h_x_re[i] - expect_x).abs() < 1e-14);
        }
        assert!((sl.du2_z - 0.5 * (0.01 + 0.09)).abs() < 1e-15);
        assert!((sl.du2_x - 0.25 * 0.18).abs() < 1e-15);
    }
}
