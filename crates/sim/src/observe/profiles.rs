//! Height profiles from samples at regular times: number density n(z), the temperatures
//! T_z = m⟨v_z²⟩, T_x = m⟨v_x² + v_y²⟩/2 and T = T_z/3 + 2T_x/3, and the mean vertical
//! velocity, in height bins, with block error bars.

use super::blocks::{BlockSums, entry, standard_error};
use serde::{Deserialize, Serialize};

/// Values kept per bin: grain-samples, Σ v_z², Σ (v_x² + v_y²)/2, Σ v_z.
const STRIDE: usize = 4;

/// Per-block sums of the profile samples. Entry 0 counts samples; bin k occupies
/// 1 + 4k … 4 + 4k.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProfileSums {
    bin_width: f64,
    z_base: f64,
    sums: BlockSums,
    /// Grain-samples above the last bin ([`super::MAX_HEIGHT_BINS`]); absent in checkpoints
    /// written before the bound (none could lie there then).
    #[serde(default)]
    above: f64,
}

/// Time-averaged profiles in the hydrodynamic units: heights in d above the floor's mean
/// surface (grain centres), n per d³, temperatures in m g d. `None` marks a bin no grain visited
/// (or, for errors, too few blocks with data).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Profiles {
    /// Bin width, d.
    pub bin_width: f64,
    /// Cross-section that converts counts to densities, d².
    pub area: f64,
    /// Bin centres, d.
    pub z: Vec<f64>,
    /// Number density ⟨N_bin⟩/(area · bin width), per d³.
    pub n: Vec<f64>,
    /// Error of n (block standard error).
    pub n_err: Vec<Option<f64>>,
    /// T_z = m⟨v_z²⟩.
    pub t_z: Vec<Option<f64>>,
    /// T_x = m⟨v_x² + v_y²⟩/2.
    pub t_x: Vec<Option<f64>>,
    /// T = T_z/3 + 2T_x/3.
    pub t: Vec<Option<f64>>,
    /// Error of T_z.
    pub t_z_err: Vec<Option<f64>>,
    /// Error of T_x.
    pub t_x_err: Vec<Option<f64>>,
    /// Error of T.
    pub t_err: Vec<Option<f64>>,
    /// Mean vertical velocity ⟨v_z⟩ (zero in a steady state up to noise), (g d)^{1/2}.
    pub v_z_mean: Vec<Option<f64>>,
    /// Complete blocks behind the error bars.
    pub blocks: usize,
    /// The fraction of grain-samples centred above the last bin (more than
    /// [`super::MAX_HEIGHT_BINS`] bins up), left out of the profiles and of the phase and wall
    /// sums on the same bins (the NMR and histogram slices stop at their own 8192th slice); 0
    /// for any bed the profiles reach to the top.
    pub fraction_above: f64,
}

impl Profiles {
    /// Profiles without bins yet, of bins `bin_width` wide over the cross-section `area`, from
    /// `blocks` complete blocks (the bins are pushed by whoever fills them).
    pub fn empty(bin_width: f64, area: f64, blocks: usize) -> Profiles {
        Profiles {
            bin_width,
            area,
            z: Vec::new(),
            n: Vec::new(),
            n_err: Vec::new(),
            t_z: Vec::new(),
            t_x: Vec::new(),
            t: Vec::new(),
            t_z_err: Vec::new(),
            t_x_err: Vec::new(),
            t_err: Vec::new(),
            v_z_mean: Vec::new(),
            blocks,
            fraction_above: 0.0,
        }
    }
}

/// Mean temperatures of one bin from its sums: (T_z, T_x, T) with T = T_z/3 + 2T_x/3
/// (Huan et al., Phys. Rev. E 69, 041302 (2004), §IV.B: the theory's T from the measured
/// components), or `None` without grain-samples.
fn temperatures(count: f64, vz2: f64, vh2: f64) -> Option<(f64, f64, f64)> {
    (count > 0.0).then(|| {
        let (tz, tx) = (vz2 / count, vh2 / count);
        (tz, tx, tz / 3.0 + 2.0 * tx / 3.0)
    })
}

impl ProfileSums {
    /// Empty sums with bins of `bin_width` whose edges are multiples of it, the lowest bin
    /// containing `z_min` (the lowest possible centre height).
    pub fn new(bin_width: f64, z_min: f64, origin: f64, block_duration: f64) -> ProfileSums {
        ProfileSums {
            bin_width,
            z_base: (z_min / bin_width).floor() * bin_width,
            sums: BlockSums::new(origin, block_duration),
            above: 0.0,
        }
    }

    /// Counts one sampling instant at time t.
    pub fn begin_sample(&mut self, t: f64) {
        self.sums.slot(t, 1)[0] += 1.0;
    }

    /// Adds a grain at height z with velocity v, sampled at time t.
    pub fn add(&mut self, t: f64, z: f64, v: [f64; 3]) {
        let Some(k) = super::height_bin(z, self.z_base, self.bin_width) else {
            self.above += 1.0;
            return;
        };
        let slot = self.sums.slot(t, 1 + STRIDE * (k + 1));
        let base = 1 + STRIDE * k;
        slot[base] += 1.0;
        slot[base + 1] += v[2] * v[2];
        slot[base + 2] += 0.5 * (v[0] * v[0] + v[1] * v[1]);
        slot[base + 3] += v[2];
    }

    /// The profiles at time `now` over the cross-section `area`.
    pub fn finish(&self, now: f64, area: f64) -> Profiles {
        let total = self.sums.totals();
        let samples = entry(&total, 0);
        let bins = (total.len().saturating_sub(1)) / STRIDE;
        let volume = area * self.bin_width;
        let blocks: Vec<&[f64]> = self.sums.complete_blocks(now).collect();
        let mut p = Profiles::empty(self.bin_width, area, blocks.len());
        let binned: f64 = (0..bins).map(|k| entry(&total, 1 + STRIDE * k)).sum();
        if self.above > 0.0 {
            p.fraction_above = self.above / (self.above + binned);
        }
        for k in 0..bins {
            let at = |s: &[f64], j: usize| entry(s, 1 + STRIDE * k + j);
            let count = at(&total, 0);
            p.z.push(self.z_base + (k as f64 + 0.5) * self.bin_width);
            p.n.push(if samples > 0.0 {
                count / (samples * volume)
            } else {
                0.0
            });
            p.n_err.push(standard_error(blocks.iter().map(|b| {
                let s = entry(b, 0);
                (s > 0.0).then(|| at(b, 0) / (s * volume))
            })));
            let temps = temperatures(count, at(&total, 1), at(&total, 2));
            p.t_z.push(temps.map(|t| t.0));
            p.t_x.push(temps.map(|t| t.1));
            p.t.push(temps.map(|t| t.2));
            let per_block: Vec<Option<(f64, f64, f64)>> = blocks
                .iter()
                .map(|b| temperatures(at(b, 0), at(b, 1), at(b, 2)))
                .collect();
            p.t_z_err
                .push(standard_error(per_block.iter().map(|t| t.map(|t| t.0))));
            p.t_x_err
                .push(standard_error(per_block.iter().map(|t| t.map(|t| t.1))));
            p.t_err
                .push(standard_error(per_block.iter().map(|t| t.map(|t| t.2))));
            p.v_z_mean
                .push((count > 0.0).then(|| at(&total, 3) / count));
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn density_and_temperature_of_known_samples() {
        let mut s = ProfileSums::new(0.5, 0.2, 0.0, 1.0);
        // two samples per block over 2 blocks; one grain at z = 0.3 (bin [0, 0.5)), v = (1, 1, 2)
        for t in [0.1, 0.6, 1.1, 1.6] {
            s.begin_sample(t);
            s.add(t, 0.3, [1.0, 1.0, 2.0]);
        }
        let p = s.finish(2.0, 4.0);
        assert_eq!(p.z, vec![0.25]);
        assert!((p.n[0] - 1.0 / (4.0 * 0.5)).abs() < 1e-15);
        assert_eq!(p.t_z[0], Some(4.0));
        assert_eq!(p.t_x[0], Some(1.0));
        assert_eq!(p.t[0], Some(4.0 / 3.0 + 2.0 / 3.0));
        assert_eq!(p.n_err[0], Some(0.0));
        assert_eq!(p.blocks, 2);
    }

    #[test]
    fn a_grain_above_the_last_bin_is_counted_not_binned() {
        // issue 31, item 10: a grain thrown far up grew every block's sums to its height
        let mut s = ProfileSums::new(0.5, 0.0, 0.0, 1.0);
        let far = 0.5 * crate::observe::MAX_HEIGHT_BINS as f64 + 1.0;
        for (i, t) in [0.1, 0.6, 1.1, 1.6].into_iter().enumerate() {
            s.begin_sample(t);
            s.add(t, 0.3, [1.0, 1.0, 2.0]);
            s.add(t, if i == 0 { 1e300 } else { far }, [0.0, 0.0, 1e3]);
        }
        assert!(s.sums.width() <= 1 + STRIDE * crate::observe::MAX_HEIGHT_BINS);
        assert_eq!(s.sums.width(), 1 + STRIDE);
        let p = s.finish(2.0, 4.0);
        assert_eq!(p.z, vec![0.25]);
        assert_eq!(p.fraction_above, 0.5);
        assert_eq!(p.t_z[0], Some(4.0));
        // the last bin itself is kept
        let mut s = ProfileSums::new(0.5, 0.0, 0.0, 1.0);
        s.begin_sample(0.1);
        s.add(0.1, far - 1.25, [0.0, 0.0, 1.0]);
        let p = s.finish(1.0, 4.0);
        assert_eq!(p.z.len(), crate::observe::MAX_HEIGHT_BINS);
        assert_eq!(p.fraction_above, 0.0);
    }
}
