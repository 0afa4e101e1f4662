//! The study's four beds as built-in scenes (`examples/*.toml`: N = 45, 60 and 80 grains at
//! Γ = 15 and N = 60 at Γ = 18, Huan et al., Phys. Rev. E 69, 041302 (2004), Table I: their
//! area densities n_A*, Garzó–Dufty at the study's fitted ε = 0.87 and the heat inputs q0* of
//! its joint fit), for the CLI's `--example NAME` and Python's `granhydro.examples.scene(NAME)`,
//! so that neither needs the repository's files.

use crate::{ProfileError, SceneSpec};

/// The scenes by name, each the text of its scene file.
pub const SCENES: [(&str, &str); 4] = [
    ("n45g15", include_str!("../../../examples/n45g15.toml")),
    ("n60g15", include_str!("../../../examples/n60g15.toml")),
    ("n80g15", include_str!("../../../examples/n80g15.toml")),
    ("n60g18", include_str!("../../../examples/n60g18.toml")),
];

/// The names of the built-in scenes, in the study's order.
pub fn names() -> Vec<&'static str> {
    SCENES.iter().map(|(name, _)| *name).collect()
}

/// A built-in scene by name (case-insensitive), labelled `example NAME` unless its file names
/// it; an unknown name is an error listing the valid ones.
pub fn scene(name: &str) -> Result<SceneSpec, ProfileError> {
    let (name, text) = SCENES
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(name.trim()))
        .ok_or_else(|| {
            ProfileError::Scene(format!(
                "unknown example `{name}`, expected one of: {}",
                names().join(", ")
            ))
        })?;
    let mut spec = SceneSpec::from_toml(text)?;
    spec.name.get_or_insert_with(|| format!("example {name}"));
    Ok(spec)
}
