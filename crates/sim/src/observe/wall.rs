//! The side wall's collisions and dissipation per height: every side-wall collision counted in
//! the height bin of the grain's centre (the profiles' bins), as rates per unit volume of the
//! density cross-section, with block errors.
//!
//! With the energy ΔE_k lost in collision k (½ m (1 − ε_sw²) v_n², v_n the velocity along the
//! wall's normal; `bounce`), the loss rate per volume in bin [z, z + Δz) is
//!
//! ```text
//! P_wall(z) = Σ_{k in bin} ΔE_k / (t_window · A · Δz)
//! ```
//!
//! in m g^{3/2} d^{-1/2} per d³ — the hydrodynamic units of the collisional loss P_c
//! (docs/physics/model.md §1.2) — with A the density area (d²) that also converts counts to the
//! profiles' n. The collision rate per volume ν_wall(z) = N_bin / (t_window · A · Δz) has units
//! (g/d)^{1/2} per d³.

use super::blocks::{BlockSums, entry, standard_error};
use serde::{Deserialize, Serialize};

/// Values kept per bin: collisions, Σ ΔE.
const STRIDE: usize = 2;

/// Per-block sums of the side-wall collisions by height.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WallSums {
    bin_width: f64,
    z_base: f64,
    origin: f64,
    block_duration: f64,
    sums: BlockSums,
}

/// The side wall's collision rate and dissipation per height (units in the module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WallProfile {
    /// Bin centres, d (the profiles' bins).
    pub z: Vec<f64>,
    /// Collisions per time and volume, ν_wall(z).
    pub collision_rate: Vec<f64>,
    /// Energy lost per time and volume, P_wall(z).
    pub loss: Vec<f64>,
    /// Block standard error of `loss` (`None` with fewer than two complete blocks).
    pub loss_err: Vec<Option<f64>>,
}

impl WallSums {
    /// Empty sums with the bins of [`super::profiles::ProfileSums::new`] (edges at multiples
    /// of `bin_width`, the lowest containing `z_min`) and its blocks.
    pub fn new(bin_width: f64, z_min: f64, origin: f64, block_duration: f64) -> WallSums {
        WallSums {
            bin_width,
            z_base: (z_min / bin_width).floor() * bin_width,
            origin,
            block_duration,
            sums: BlockSums::new(origin, block_duration),
        }
    }

    /// Counts a side-wall collision at time t of a grain centred at height z that lost the
    /// energy `dissipated`.
    pub fn add(&mut self, t: f64, z: f64, dissipated: f64) {
        let Some(k) = super::height_bin(z, self.z_base, self.bin_width) else {
            return;
        };
        let slot = self.sums.slot(t, STRIDE * (k + 1));
        slot[STRIDE * k] += 1.0;
        slot[STRIDE * k + 1] += dissipated;
    }

    /// The rates at time `now` over the density cross-section `area` (d²).
    pub fn finish(&self, now: f64, area: f64) -> WallProfile {
        let total = self.sums.totals();
        let bins = total.len() / STRIDE;
        let per_time_volume = 1.0 / ((now - self.origin) * area * self.bin_width);
        let per_block_volume = 1.0 / (self.block_duration * area * self.bin_width);
        let blocks: Vec<&[f64]> = self.sums.complete_blocks(now).collect();
        let mut w = WallProfile {
            z: Vec::with_capacity(bins),
            collision_rate: Vec::with_capacity(bins),
            loss: Vec::with_capacity(bins),
            loss_err: Vec::with_capacity(bins),
        };
        for k in 0..bins {
            w.z.push(self.z_base + (k as f64 + 0.5) * self.bin_width);
            w.collision_rate
                .push(entry(&total, STRIDE * k) * per_time_volume);
            w.loss.push(entry(&total, STRIDE * k + 1) * per_time_volume);
            w.loss_err.push(standard_error(
                blocks
                    .iter()
                    .map(|b| Some(entry(b, STRIDE * k + 1) * per_block_volume)),
            ));
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_per_volume_of_known_collisions() {
        // blocks of 1 from t = 0; bins of 0.5 from 0; area 4
        let mut s = WallSums::new(0.5, 0.2, 0.0, 1.0);
        s.add(0.1, 0.3, 2.0); // block 0, bin 0
        s.add(1.5, 0.3, 4.0); // block 1, bin 0
        s.add(1.6, 1.2, 1.0); // block 1, bin 2
        let w = s.finish(2.0, 4.0);
        assert_eq!(w.z, vec![0.25, 0.75, 1.25]);
        let volume_time = 2.0 * 4.0 * 0.5;
        assert_eq!(
            w.collision_rate,
            vec![2.0 / volume_time, 0.0, 1.0 / volume_time]
        );
        assert_eq!(w.loss, vec![6.0 / volume_time, 0.0, 1.0 / volume_time]);
        // block values 2/2 and 4/2 in bin 0: mean 1.5, standard error 0.5
        assert!((w.loss_err[0].unwrap() - 0.5).abs() < 1e-15);
        assert_eq!(w.loss_err[1], Some(0.0));
    }
}
