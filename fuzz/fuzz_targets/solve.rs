//! The profile solver on fuzzed beds: the input picks a closure, ε, n_A* and q0* over the
//! ranges a bed accepts (log-uniform); a solve never panics, and a profile that comes back is
//! finite and valid (heights increasing from 0, densities and temperatures positive, the mass
//! identity ∫n dz = n_A*).
#![no_main]

use granhydro_closures::{closure_by_name, registered};
use granhydro_integrator::{Bed, Drive, ProfileOptions};
use libfuzzer_sys::fuzz_target;

/// A number in [0, 1] from two bytes.
fn unit(b: &[u8], i: usize) -> f64 {
    let hi = *b.get(2 * i).unwrap_or(&0) as u16;
    let lo = *b.get(2 * i + 1).unwrap_or(&0) as u16;
    f64::from((hi << 8) | lo) / f64::from(u16::MAX)
}

fuzz_target!(|data: &[u8]| {
    let names = registered();
    let Some(&pick) = data.first() else { return };
    let info = &names[usize::from(pick) % names.len()];
    let rest = &data[1..];
    let restitution = 0.5 + 0.5 * unit(rest, 0);
    let area_density = 10f64.powf(-3.0 + 4.0 * unit(rest, 1));
    let heat_input = 10f64.powf(-2.0 + 5.0 * unit(rest, 2));
    let Ok(closure) = closure_by_name(info.name, Some(restitution), None) else {
        return;
    };
    let drive = if restitution == 1.0 {
        Drive::Temperature(heat_input)
    } else {
        Drive::HeatInput(heat_input)
    };
    let Ok(bed) = Bed::new(area_density, drive) else {
        return;
    };
    let Ok(profile) = bed.solve(closure.as_ref(), &ProfileOptions::default()) else {
        return;
    };
    let mesh = profile.mesh();
    assert!(!mesh.is_empty());
    let mut last = -1.0;
    for p in &mesh {
        for v in [
            p.height,
            p.column_mass,
            p.density,
            p.temperature,
            p.heat_flux,
        ] {
            assert!(v.is_finite(), "{p:?}");
        }
        assert!(p.density > 0.0 && p.temperature > 0.0, "{p:?}");
        assert!(p.height >= last, "heights not increasing at {p:?}");
        last = p.height;
    }
    assert!(mesh[0].height.abs() < 1e-9 * (1.0 + mesh[mesh.len() - 1].height));
    let mass = mesh[0].column_mass;
    assert!(
        (mass - area_density).abs() <= 1e-6 * area_density,
        "∫n dz = {mass} vs {area_density}"
    );
});
