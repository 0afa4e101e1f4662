//! Reference systems shared by the tests, the benchmark and users: the study's vibrated bed, an
//! elastic periodic cube and an elastic column over a static floor.

use crate::spec::{ContainerSpec, CubeSpec, FloorSpec, RunSpec, SimSpec, WaveformKind};

fn run(seed: u64) -> RunSpec {
    RunSpec {
        warmup_s: None,
        duration_s: None,
        warmup: None,
        duration: None,
        bin_width: None,
        seed: Some(seed),
        sample_interval_s: None,
        sample_interval: None,
        tc_s: None,
        tc: None,
        blocks: None,
        initial_temperature: None,
        check_overlaps: None,
        phase_bins: None,
        sampling: None,
    }
}

/// The study's reference bed (Huan et al., Phys. Rev. E 69, 041302 (2004), §III–IV): N = 60
/// mustard seeds (d = 1.84 mm, m = 4.98 mg) in a 9 mm tube, sine floor at 50 Hz and Γ = 15,
/// ε = 0.87, wall and floor restitution 0.9; warm-up and measured time in seconds.
pub fn study_bed(warmup_s: f64, duration_s: f64, seed: u64) -> SimSpec {
    SimSpec {
        particles: 60,
        grain_diameter_mm: Some(1.84),
        grain_mass_mg: Some(4.98),
        restitution: 0.87,
        gravity_m_s2: None,
        container: Some(ContainerSpec {
            tube_diameter_mm: Some(9.0),
            wall_restitution: Some(0.9),
            side_box: None,
            width: None,
            density_diameter_mm: None,
            lid_height_mm: None,
            lid_restitution: None,
        }),
        floor: Some(FloorSpec {
            waveform: WaveformKind::Sine,
            frequency_hz: Some(50.0),
            gamma: Some(15.0),
            amplitude_mm: None,
            restitution: 0.9,
        }),
        cube: None,
        run: RunSpec {
            warmup_s: Some(warmup_s),
            duration_s: Some(duration_s),
            ..run(seed)
        },
        histograms: None,
        nmr: None,
    }
}

/// An elastic hard-sphere gas in a periodic cube at packing fraction φ (d = m = 1, initial
/// temperature 1); warm-up and measured time in time units.
pub fn elastic_cube(
    particles: usize,
    packing_fraction: f64,
    warmup: f64,
    duration: f64,
    seed: u64,
) -> SimSpec {
    SimSpec {
        particles,
        grain_diameter_mm: None,
        grain_mass_mg: None,
        restitution: 1.0,
        gravity_m_s2: None,
        container: None,
        floor: None,
        cube: Some(CubeSpec {
            width: None,
            packing_fraction: Some(packing_fraction),
        }),
        run: RunSpec {
            warmup: Some(warmup),
            duration: Some(duration),
            ..run(seed)
        },
        histograms: None,
        nmr: None,
    }
}

/// An elastic column: N grains of d = 1 mm in a tube of `tube_diameters` grain diameters over a
/// static floor, every restitution 1, initial temperature `temperature` (m g d). Its total
/// energy is conserved exactly.
pub fn elastic_column(
    particles: usize,
    tube_diameters: f64,
    temperature: f64,
    duration_s: f64,
    seed: u64,
) -> SimSpec {
    SimSpec {
        particles,
        grain_diameter_mm: Some(1.0),
        grain_mass_mg: None,
        restitution: 1.0,
        gravity_m_s2: None,
        container: Some(ContainerSpec {
            tube_diameter_mm: Some(tube_diameters),
            wall_restitution: Some(1.0),
            side_box: None,
            width: None,
            density_diameter_mm: None,
            lid_height_mm: None,
            lid_restitution: None,
        }),
        floor: Some(FloorSpec {
            waveform: WaveformKind::Static,
            frequency_hz: None,
            gamma: None,
            amplitude_mm: None,
            restitution: 1.0,
        }),
        cube: None,
        run: RunSpec {
            duration_s: Some(duration_s),
            initial_temperature: Some(temperature),
            ..run(seed)
        },
        histograms: None,
        nmr: None,
    }
}
