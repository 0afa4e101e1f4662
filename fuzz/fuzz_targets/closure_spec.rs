//! Closure specifications in TOML and JSON: never a panic; an accepted closure evaluates at a
//! moderate state to finite coefficients or a typed error, never a NaN passed on.
#![no_main]

use granhydro_closures::{State, closure_from_json, closure_from_toml};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for closure in [closure_from_toml(text), closure_from_json(text)] {
        let Ok(closure) = closure else { continue };
        let e = closure.restitution();
        assert!(e > 0.0 && e <= 1.0, "accepted ε = {e}");
        for density in [1e-6, 0.1, 0.5, 0.9] {
            if let Ok(c) = closure.coefficients(State::new(density, 1.0)) {
                for (name, v) in c.fields() {
                    assert!(v.is_finite(), "{name} = {v} at n* = {density}");
                }
            }
        }
    }
});
