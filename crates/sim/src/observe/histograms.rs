//! Velocity distributions per height slice: histograms of v_z and of the horizontal components
//! (v_x and v_y pooled), from the same regular samples as the profiles.

use serde::{Deserialize, Serialize};

/// Counts of one slice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct SliceCounts {
    grain_samples: u64,
    v_z: Vec<u64>,
    v_x: Vec<u64>,
    v_z_outside: u64,
    v_x_outside: u64,
}

/// Running histogram counts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HistogramSums {
    slice_width: f64,
    z_base: f64,
    velocity_max: f64,
    bins: usize,
    slices: Vec<SliceCounts>,
}

/// One height slice's distributions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HistogramSlice {
    /// Lower edge, d.
    pub z_low: f64,
    /// Upper edge, d.
    pub z_high: f64,
    /// Grain-samples in the slice.
    pub samples: u64,
    /// Probability density of v_z per bin (fraction per unit velocity; the fraction outside the
    /// range is `v_z_outside / samples`).
    pub v_z_pdf: Vec<f64>,
    /// Probability density of a horizontal component.
    pub v_x_pdf: Vec<f64>,
    /// Raw counts of v_z.
    pub v_z_counts: Vec<u64>,
    /// Raw counts of v_x and v_y together (two per grain-sample).
    pub v_x_counts: Vec<u64>,
    /// v_z samples outside ±`velocity_max`.
    pub v_z_outside: u64,
    /// Horizontal samples outside the range.
    pub v_x_outside: u64,
}

/// Velocity histograms per height slice; velocities in (g d)^{1/2}.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VelocityHistograms {
    /// Slice height, d.
    pub slice_width: f64,
    /// Velocity range ±max.
    pub velocity_max: f64,
    /// Bin centres.
    pub velocity: Vec<f64>,
    /// Slices from the bottom up.
    pub slices: Vec<HistogramSlice>,
}

impl HistogramSums {
    /// Empty counts; slice edges are multiples of `slice_width`, the lowest slice containing
    /// `z_min`.
    pub fn new(slice_width: f64, z_min: f64, velocity_max: f64, bins: usize) -> HistogramSums {
        HistogramSums {
            slice_width,
            z_base: (z_min / slice_width).floor() * slice_width,
            velocity_max,
            bins,
            slices: Vec::new(),
        }
    }

    fn bin(&self, v: f64) -> Option<usize> {
        let x = (v + self.velocity_max) / (2.0 * self.velocity_max) * self.bins as f64;
        (x >= 0.0 && x < self.bins as f64).then_some(x as usize)
    }

    /// Adds one grain-sample at height z with velocity v.
    pub fn add(&mut self, z: f64, v: [f64; 3]) {
        let Some(k) = super::height_bin(z, self.z_base, self.slice_width) else {
            return;
        };
        if self.slices.len() <= k {
            let empty = SliceCounts {
                grain_samples: 0,
                v_z: vec![0; self.bins],
                v_x: vec![0; self.bins],
                v_z_outside: 0,
                v_x_outside: 0,
            };
            self.slices.resize(k + 1, empty);
        }
        let bz = self.bin(v[2]);
        let bx = [self.bin(v[0]), self.bin(v[1])];
        let s = &mut self.slices[k];
        s.grain_samples += 1;
        match bz {
            Some(b) => s.v_z[b] += 1,
            None => s.v_z_outside += 1,
        }
        for b in bx {
            match b {
                Some(b) => s.v_x[b] += 1,
                None => s.v_x_outside += 1,
            }
        }
    }

    /// The normalized histograms.
    pub fn finish(&self) -> VelocityHistograms {
        let width = 2.0 * self.velocity_max / self.bins as f64;
        let pdf = |counts: &[u64], total: u64| -> Vec<f64> {
            counts
                .iter()
                .map(|&c| {
                    if total > 0 {
                        c as f64 / (total as f64 * width)
                    } else {
                        0.0
                    }
                })
                .collect()
        };
        VelocityHistograms {
            slice_width: self.slice_width,
            velocity_max: self.velocity_max,
            velocity: (0..self.bins)
                .map(|b| -self.velocity_max + (b as f64 + 0.5) * width)
                .collect(),
            slices: self
                .slices
                .iter()
                .enumerate()
                .map(|(k, s)| HistogramSlice {
                    z_low: self.z_base + k as f64 * self.slice_width,
                    z_high: self.z_base + (k + 1) as f64 * self.slice_width,
                    samples: s.grain_samples,
                    v_z_pdf: pdf(&s.v_z, s.grain_samples),
                    v_x_pdf: pdf(&s.v_x, 2 * s.grain_samples),
                    v_z_counts: s.v_z.clone(),
                    v_x_counts: s.v_x.clone(),
                    v_z_outside: s.v_z_outside,
                    v_x_outside: s.v_x_outside,
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pdf_integrates_to_the_fraction_in_range() {
        let mut h = HistogramSums::new(1.0, 0.0, 2.0, 4);
        for v in [-1.5, -0.5, 0.5, 0.5, 3.0] {
            h.add(0.5, [v, 0.0, v]);
        }
        let out = h.finish();
        let s = &out.slices[0];
        assert_eq!(s.v_z_counts, vec![1, 1, 2, 0]);
        assert_eq!(s.v_z_outside, 1);
        let integral: f64 = s.v_z_pdf.iter().sum::<f64>() * 1.0;
        assert!((integral - 0.8).abs() < 1e-15);
        assert_eq!(out.velocity, vec![-1.5, -0.5, 0.5, 1.5]);
        // v_y = 0 for all five: lands in bin 2
        assert_eq!(s.v_x_counts, vec![1, 1, 2 + 5, 0]);
    }
}
