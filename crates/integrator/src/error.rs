//! Typed errors of the profile solver.

use granhydro_closures::ClosureError;
use granhydro_ode::IntegrationError;
use granhydro_text::{decimals, short_number};
use thiserror::Error;

/// Why no profile was returned. Every variant says what is wrong and, where it applies, what is
/// valid or where in the bed it happened (column mass s = grains per d² above the point).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ProfileError {
    /// A number outside its valid range.
    #[error("invalid {name} = {value:?}: must be {expected}")]
    InvalidInput {
        /// What the number is.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The valid range.
        expected: &'static str,
    },
    /// A scene gives more than one or none of `heat_input`, `temperature` and `floor`.
    #[error(
        "the scene gives {found} of `heat_input`, `temperature` and `floor`: give exactly one \
         (heat_input q0* > 0; temperature T* > 0 for an elastic bed with ε = 1; or a floor \
         condition such as floor = {{ type = \"sine-floor\", velocity_amplitude = 3.49, \
         restitution = 0.9 }} that predicts q0*)"
    )]
    Drive {
        /// "more than one" or "neither".
        found: &'static str,
    },
    /// The closure rejected a state or its parameters.
    #[error(transparent)]
    Closure(#[from] ClosureError),
    /// A scene file (TOML or JSON) could not be read: the parser's message, which names the key
    /// and the line.
    #[error("{0}")]
    Scene(String),
    /// A sink whose heat flux diverges at the free surface: its dilute form c n T^{3/2}
    /// integrates to a finite flux only for a dilute exponent ν > -1/6
    /// (docs/physics/sinks.md §3).
    #[error(
        "no free surface with the sinks: `{closure}` has the dilute exponent ν = {nu}, so a \
         sink ∝ n T^{{3/2}} would carry an infinite heat flux out through the top (the sinks \
         need ν > -1/6; drop the sink or use a closure whose top is less hot)"
    )]
    SinkAtTop {
        /// The closure.
        closure: &'static str,
        /// Its dilute exponent ν.
        nu: f64,
    },
    /// No heat input in the floor condition's bracket balances it against the model's floor
    /// state (`floor::solve_floor`).
    #[error("the floor condition {floor} balances no heat input q0* in [{low}, {high}]: {why}")]
    FloorUnbalanced {
        /// The floor condition's description.
        floor: String,
        /// The bracket.
        low: f64,
        high: f64,
        /// Why not.
        why: &'static str,
    },
    /// A lossy sink in an isothermal atmosphere (no heat input replaces what it takes).
    #[error(
        "the sink {sink} takes energy out of the bed, so an isothermal atmosphere at a fixed \
         temperature is no steady state: give a heat input q0* (and ε < 1) instead of a \
         temperature, or drop the sink"
    )]
    SinkWithoutHeatInput {
        /// The sink's description.
        sink: String,
    },
    /// ε = 1 with q0 > 0: no dissipation, so no steady state (docs/physics/model.md §4.3).
    #[error(
        "no steady state without dissipation: `{closure}` has ε = 1 (P_c = 0), so the heat input \
         q0* = {heat_input:?} can never be dissipated and the bed heats up forever; use ε < 1, or \
         for ε = 1 and q0* = 0 the isothermal atmosphere at a chosen temperature"
    )]
    NoDissipation {
        /// Closure name.
        closure: &'static str,
        /// The heat input given.
        heat_input: f64,
    },
    /// The closure's dilute limit does not let the heat flux vanish at the free surface: its
    /// conductivity k or loss Z is not > 0, or m/k ≥ 4/5. The message names the condition that
    /// fails, with its numbers.
    #[error(
        "no steady free surface: in the dilute limit of `{closure}`{}, {} (docs/physics/model.md \
         §4.4), so the theory has no steady bed here",
        at_restitution(*restitution), free_surface_failure(*conductivity, *loss, *ratio, *nu)
    )]
    NoFreeSurface {
        /// Closure name.
        closure: &'static str,
        /// ε, where the limit comes from a closure.
        restitution: Option<f64>,
        /// k = κ/√T* of the dilute limit (must be > 0).
        conductivity: f64,
        /// Z = P_c/(n*² T*^{3/2}) of the dilute limit (must be > 0).
        loss: f64,
        /// m/k of the dilute limit (must be < 4/5).
        ratio: f64,
        /// ν = -m/(4(k-m)).
        nu: f64,
    },
    /// The bed reaches the densest fluid state of its pair correlation (random close packing,
    /// or the model's pole where that lies below) before the bottom: no fluid steady state
    /// carries this heat input.
    #[error(
        "the bed reaches close packing: n* = {} (φ = {:.4}) at column mass \
         s = {column_mass:.4e} grains per d² below the free surface (n_A* = {}); \
         the densest fluid state is n* = {} (φ = {limit_phi:.4}{}); no fluidized steady \
         state: raise the {drive} or lower the area density",
        decimals(*density, 6), std::f64::consts::PI / 6.0 * density, short_number(*area_density),
        decimals(*limit, 6), limit_origin(model, *limit_phi, *pole_phi)
    )]
    ReachesPacking {
        /// Pair-correlation model.
        model: &'static str,
        /// The densest fluid state n* (the cap of the profile solver is (1 - packing margin) of
        /// it).
        limit: f64,
        /// Its solid fraction.
        limit_phi: f64,
        /// The pole of the pair correlation, as a solid fraction.
        pole_phi: f64,
        /// The density reached.
        density: f64,
        /// Where (column mass above the point).
        column_mass: f64,
        /// n_A*.
        area_density: f64,
        /// What drives the bed: "heat input", or "temperature" for an isothermal atmosphere.
        drive: &'static str,
    },
    /// A dilute theory's temperature falls to zero (its density diverges) before the bottom.
    #[error(
        "the temperature of `{closure}` falls to zero (n* > {density:.3e}) at column mass \
         s = {column_mass:.4e} (n_A* = {area_density:?}): no steady state carries this heat input"
    )]
    Collapse {
        /// Closure name.
        closure: &'static str,
        /// The density reached.
        density: f64,
        /// Where.
        column_mass: f64,
        /// n_A*.
        area_density: f64,
    },
    /// On the way down from the free surface the heat flux fell below the range of f64 for
    /// every top that does not pack: the bed is far too dissipative or too heavy to carry its
    /// heat input to a free surface.
    #[error(
        "the heat flux falls below the range of double precision (q* < 2.2e-308) at column mass \
         s = {column_mass:.4e} on the way down from the free surface (n_A* = {area_density:?}, \
         q0* = {heat_input:?}): the bed is far too dissipative or too heavy for a fluidized steady \
         state; raise the heat input or ε, or lower the area density"
    )]
    FluxUnderflow {
        /// Where (column mass above the point).
        column_mass: f64,
        /// n_A*.
        area_density: f64,
        /// q0*.
        heat_input: f64,
    },
    /// The integrator failed on the way down from the free surface.
    #[error(
        "integration failed{} (n_A* = {area_density:?}): {source}",
        at(column_mass)
    )]
    Integration {
        /// Where (column mass above the point), where known.
        column_mass: Option<f64>,
        /// n_A*.
        area_density: f64,
        /// The integrator's error.
        #[source]
        source: IntegrationError,
    },
    /// The shooting on the top amplitude found no root.
    #[error(
        "shooting did not converge after {iterations} integrations{}; {reason}",
        last_miss(miss)
    )]
    NoConvergence {
        /// Integrations done.
        iterations: usize,
        /// The last miss ln(q(n_A)/q0), if a shot reached the floor.
        miss: Option<f64>,
        /// What went wrong.
        reason: &'static str,
    },
    /// The computed profile fails its own identity checks: it varies too violently to be
    /// represented in double precision. Either a theory is far outside its range (a dilute
    /// theory with densities of 1e20 in a layer thinner than the rounding of its height), or
    /// the bed is so tall (z* ~ 1e12 for q0* ~ 1e9) that heights counted from the floor cannot
    /// resolve its thinnest layers.
    #[error(
        "the profile cannot be resolved in double precision: mass residual {mass_residual:.2e}, \
         energy residual {energy_residual:.2e} (limit {limit:.1e}); peak density n* = \
         {peak_density:.3e}, resolved top at z* = {top_height:.3e}: {}",
        unresolved_cause(*top_height)
    )]
    Unresolved {
        /// Relative residual of ∫n dz = n_A.
        mass_residual: f64,
        /// Relative residual of ∫P_c dz = q0.
        energy_residual: f64,
        /// The limit applied, max(100 tolerance, 1e-6).
        limit: f64,
        /// The largest density of the profile.
        peak_density: f64,
        /// Height of the resolved top, z*.
        top_height: f64,
    },
    /// The collocation solve of the two-temperature equations failed (docs/physics/two-temperature.md).
    #[error(
        "the two-temperature profile was not solved (n_A* = {area_density:?}, q0* = \
         {heat_input:?}): {source}"
    )]
    BoundaryValue {
        /// n_A*.
        area_density: f64,
        /// q0*.
        heat_input: f64,
        /// The collocation solver's error.
        #[source]
        source: granhydro_ode::BvpError,
    },
    /// A non-finite number appeared in the profile.
    #[error("non-finite {quantity}{}", at(column_mass))]
    NonFinite {
        /// Which quantity.
        quantity: &'static str,
        /// Where (column mass above the point), where known.
        column_mass: Option<f64>,
    },
}

impl ProfileError {
    /// Whether the error is bad input (a number out of range, a scene without its drive or with
    /// both, an unreadable scene, a closure that refuses its parameters, ε = 1 with a heat
    /// input) rather than a numerical outcome of a valid bed. The one place this rule lives: the
    /// CLI's exit code (2 against 1) and the Python exception (`InputError` against
    /// `SolveError`) both follow it.
    pub fn is_input(&self) -> bool {
        match self {
            // the theory, not the input, failed: a coefficient left the physical range, or the
            // profile left the closure's domain
            ProfileError::Closure(
                granhydro_closures::ClosureError::NonPhysical { .. }
                | granhydro_closures::ClosureError::OutsideDomain { .. },
            ) => false,
            ProfileError::InvalidInput { .. }
            | ProfileError::Drive { .. }
            | ProfileError::Scene(_)
            | ProfileError::Closure(_)
            | ProfileError::NoDissipation { .. }
            | ProfileError::SinkWithoutHeatInput { .. } => true,
            _ => false,
        }
    }

    /// The error's kind as a short kebab-case name (`reaches-packing`, `no-free-surface`, …):
    /// the `outcome` of a parameter study's row. One name per variant.
    pub fn kind(&self) -> &'static str {
        match self {
            ProfileError::InvalidInput { .. } => "invalid-input",
            ProfileError::Drive { .. } => "drive",
            ProfileError::Closure(_) => "closure",
            ProfileError::Scene(_) => "scene",
            ProfileError::NoDissipation { .. } => "no-dissipation",
            ProfileError::NoFreeSurface { .. } => "no-free-surface",
            ProfileError::SinkAtTop { .. } => "sink-at-top",
            ProfileError::FloorUnbalanced { .. } => "floor-unbalanced",
            ProfileError::SinkWithoutHeatInput { .. } => "sink-without-heat-input",
            ProfileError::ReachesPacking { .. } => "reaches-packing",
            ProfileError::Collapse { .. } => "collapse",
            ProfileError::FluxUnderflow { .. } => "flux-underflow",
            ProfileError::Integration { .. } => "integration",
            ProfileError::NoConvergence { .. } => "no-convergence",
            ProfileError::Unresolved { .. } => "unresolved",
            ProfileError::BoundaryValue { .. } => "boundary-value",
            ProfileError::NonFinite { .. } => "non-finite",
        }
    }
}

/// Why a profile is unresolved: heights of 1e8 diameters and more keep fewer than 8 digits for
/// a layer of one diameter.
fn unresolved_cause(top_height: f64) -> &'static str {
    if top_height > 1e8 {
        "the bed is too tall for its thinnest layers to be resolved by heights from the floor"
    } else {
        "the closure is far outside its range here"
    }
}

/// Where the packing limit comes from: the pole, random close packing, or a chosen maximum.
fn limit_origin(model: &str, limit_phi: f64, pole_phi: f64) -> String {
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    if same(limit_phi, pole_phi) {
        format!(": the pole of the {model} pair correlation")
    } else if same(
        limit_phi,
        granhydro_closures::pair_correlation::RANDOM_CLOSE_PACKING,
    ) {
        format!(": random close packing; the {model} pole at φ = {pole_phi} is not a fluid state")
    } else {
        format!(": the chosen maximum solid fraction; the {model} pole is at φ = {pole_phi}")
    }
}

/// " at ε = …" where ε is known.
fn at_restitution(e: Option<f64>) -> String {
    e.map_or_else(String::new, |e| format!(" at ε = {}", short_number(e)))
}

/// Which condition of a free surface a dilute limit breaks, with its numbers (the first of:
/// k > 0, Z > 0, m/k < 4/5 i.e. ν > -1), so that the numbers shown are those that fail.
fn free_surface_failure(k: f64, z: f64, ratio: f64, nu: f64) -> String {
    if !(k.is_finite() && k > 0.0) {
        format!(
            "the heat conductivity κ/√T* → k = {} is not > 0, so no heat flux can carry the \
             heat input up to a free surface",
            short_number(k)
        )
    } else if !(z.is_finite() && z > 0.0) {
        format!(
            "the collisional loss P_c/(n*² T*^(3/2)) → Z = {} is not > 0, so the heat input is \
             not dissipated",
            short_number(z)
        )
    } else if ratio.is_finite() && ratio >= 1.0 {
        // ν = -m/(4(k − m)) changes sign at m = k: quote the condition on m/k alone
        format!(
            "nμ/(κT) = m/k = {} ≥ 1, where the dilute solution has no decaying top at all; a \
             heat flux that vanishes at the top needs m/k < 4/5 (ν = -m/(4(k − m)) > -1)",
            decimals(ratio, 4)
        )
    } else if ratio.is_finite() {
        format!(
            "nμ/(κT) = m/k = {} (ν = {}); a heat flux that vanishes at the top needs ν > -1, \
             i.e. m/k < 4/5",
            decimals(ratio, 4),
            decimals(nu, 4)
        )
    } else {
        format!(
            "nμ/(κT) = m/k = {} is not finite; a heat flux that vanishes at the top needs m/k \
             < 4/5",
            short_number(ratio)
        )
    }
}

/// ": ln(q(n_A)/q0) = …" where a shot reached the floor.
fn last_miss(miss: &Option<f64>) -> String {
    miss.map_or_else(String::new, |m| format!(": ln(q(n_A)/q0) = {m:e}"))
}

/// " at column mass s = …" where the place is known (a message never shows a NaN).
fn at(column_mass: &Option<f64>) -> String {
    match column_mass {
        Some(s) if s.is_finite() => format!(" at column mass s = {s:e}"),
        _ => String::new(),
    }
}
