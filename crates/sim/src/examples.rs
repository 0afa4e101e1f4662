//! The study's four beds as simulation files, built in (`examples/sim/*.toml`: N = 45, 60 and
//! 80 mustard seeds at Γ = 15 and N = 60 at Γ = 18 in the tube of Huan et al., Phys. Rev. E 69,
//! 041302 (2004), with the restitutions each file states), for Python's
//! `granhydro.examples.simulation(NAME)`, so that no file of the repository is needed.

/// The simulation files by name, each its text.
pub const SPECS: [(&str, &str); 4] = [
    ("n45g15", include_str!("../../../examples/sim/n45g15.toml")),
    ("n60g15", include_str!("../../../examples/sim/n60g15.toml")),
    ("n80g15", include_str!("../../../examples/sim/n80g15.toml")),
    ("n60g18", include_str!("../../../examples/sim/n60g18.toml")),
];

/// The names of the built-in simulation files, in the study's order.
pub fn names() -> Vec<&'static str> {
    SPECS.iter().map(|(name, _)| *name).collect()
}

/// The text of a built-in simulation file by name (case-insensitive), or the valid names.
pub fn text(name: &str) -> Result<&'static str, String> {
    SPECS
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(name.trim()))
        .map(|(_, text)| *text)
        .ok_or_else(|| {
            format!(
                "unknown simulation example `{name}`, expected one of: {}",
                names().join(", ")
            )
        })
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_built_in_file_is_a_valid_simulation() {
        for name in super::names() {
            let spec = crate::SimSpec::from_toml_str(super::text(name).unwrap()).unwrap();
            crate::Simulation::new(&spec).unwrap();
        }
        assert!(
            super::text("n61g15")
                .unwrap_err()
                .contains("n45g15, n60g15")
        );
    }
}
