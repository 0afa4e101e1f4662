//! # granhydro-sim
//!
//! Event-driven molecular dynamics (EDMD) of smooth inelastic hard spheres: a vibrated bed
//! under gravity, in a tube or a box with periodic sides, and a gravity-free periodic cube.
//! It produces the time-averaged profiles, floor energy balance and virtual NMR signal that the
//! hydrodynamic theory of a vibrofluidized bed (Huan et al., Phys. Rev. E 69, 041302 (2004)) is
//! compared with.
//!
//! ## Model
//!
//! N spheres of diameter d and mass m, grain–grain normal restitution ε (constant, no friction).
//! Between events every grain flies on a parabola under gravity g ([`dynamics`]). Events are
//! found exactly:
//! - grain–grain contact is the root of a quadratic, because gravity cancels in the relative
//!   motion ([`pair`]);
//! - the floor moves as z_f(t) = A sin ωt, as a sawtooth, a triangle, or not at all; the
//!   earliest contact with a sine floor comes from a root search that advances a lower bound
//!   using |F''| ≤ g + Aω², so it is never missed and never found twice; piecewise-linear
//!   floors are solved exactly piece by piece ([`walls::floor`]);
//! - a tube wall confines centres to radius (D − d)/2 (a quadratic in the horizontal motion);
//!   a lid is flat; periodic sides are handled by the cell list ([`walls`], [`cells`]).
//!
//! Walls are infinitely massive: v_n' = V − ε_w (v_n − V) with V the wall's velocity. Cell
//! crossings are events; each grain holds only its earliest event in a 4-ary tournament tree; a
//! pair event is stale once the partner has collided since it was predicted, and is dropped
//! when it comes up ([`queue`], [`sim`]). Without walls a cell crossing scans only the newly
//! adjacent layer of cells, the grain's previous earliest pair event standing in for the rest.
//! Grains are updated lazily: each stores the time of its last update and is advanced only when
//! an event touches it. [`mod@reference`] holds the systems the tests and the benchmark share.
//!
//! ## Units
//!
//! With gravity: d = m = g = 1, so lengths are in d, time in (d/g)^{1/2}, velocities in
//! (g d)^{1/2}, energies and temperatures in m g d, power in m g^{3/2} d^{1/2}. The spec is in
//! SI and [`spec::SiUnits`] converts back (g = 9.80665 m/s² unless the spec sets `gravity_m_s2`).
//! Heights are those of grain centres above the floor's *mean* surface, so a grain resting on
//! the floor at its mean position is at z = 0.5. Number densities are per d³ over the cross
//! section π D²/4 of the tube's inner diameter (or `density_diameter_mm`, e.g. the study's
//! effective 8.7 mm), or W² for the periodic box. In the periodic cube d = m = 1 and the time
//! unit makes the temperature scale 1.
//!
//! ## Inelastic collapse: the TC rule
//!
//! Inelastic hard spheres can collide infinitely often in finite time. Following Luding &
//! McNamara (Granular Matter 1, 113 (1998)), a collision is elastic when either grain (for a
//! wall collision: the grain) collided less than t_c before it. t_c is `run.tc_s` for the bed
//! (default 2.5 µs, the largest at which the study bed's profiles no longer depend on it; 0
//! turns the rule off) and `run.tc` for the cube (default off). Every activation is counted
//! ([`sim::TcCounts`]). In the study's bed the rule acts on a small share of grain–grain
//! collisions but on many wall collisions: a grain sliding along the curved tube wall, or resting on the floor between
//! kicks, bounces ever faster with ε_sw, ε_w < 1, and the rule caps that sequence (those
//! collisions are elastic and dissipate nothing). Should events still pile up without time
//! advancing, the run stops with [`sim::SimError::Collapse`] instead of hanging.
//!
//! ## Observables
//!
//! Samples at regular times give n(z), T_z(z) = m⟨v_z²⟩, T_x(z) = m⟨v_x² + v_y²⟩/2,
//! T = T_z/3 + 2T_x/3 and velocity histograms per slice, with error bars from block averages.
//! The floor's impulse rate (N m g in a steady state), its work (the power input), the
//! impulse-weighted floor velocity at impact and the dissipation at grain–grain, side-wall, lid
//! and floor collisions are tallied so that power input = total dissipation holds exactly up to
//! the change of stored energy. Virtual NMR gives h(q, z) = ⟨cos q Δu⟩ (and the sine part) for
//! displacements Δu along z and x over a window Δt ([`observe`]).
//!
//! ## Verification
//!
//! The crate's tests check, with fixed seeds: the elastic hard-sphere pressure against
//! Carnahan–Starling at φ = 0.1 … 0.4 and the collision frequency against Enskog; conservation
//! of energy over 10⁷ collisions and no overlap beyond 1e-10 d; the floor root search against a
//! brute-force scan of 10⁵ trajectories and the period-1 orbit of a bouncing ball; the impulse
//! and energy balance of the study's bed; and bit-identical continuation from a checkpoint.
//!
//! ```
//! use granhydro_sim::{SimSpec, Simulation};
//! let spec = SimSpec::from_toml_str(r#"
//!     particles = 60
//!     grain_diameter_mm = 1.84
//!     grain_mass_mg = 4.98
//!     restitution = 0.87
//!     [container]
//!     tube_diameter_mm = 9.0
//!     wall_restitution = 0.9
//!     [floor]
//!     waveform = "sine"
//!     frequency_hz = 50.0
//!     gamma = 15.0
//!     restitution = 0.9
//!     [run]
//!     warmup_s = 0.05
//!     duration_s = 0.05
//!     seed = 1
//! "#).unwrap();
//! let mut sim = Simulation::new(&spec).unwrap();
//! sim.run_to_end(None).unwrap();
//! let results = sim.results().unwrap();
//! assert!(results.summary.collisions.total > 0);
//! ```

pub mod cells;
pub mod dynamics;
pub mod ensemble;
pub mod examples;
pub mod observe;
pub mod pair;
pub mod queue;
pub mod reference;
pub mod rng;
pub mod sim;
pub mod spec;
pub mod trajectory;
pub mod walls;

pub use observe::{
    NmrSignal, PhaseCell, PhaseProfiles, Profiles, SeriesPoint, ThermalBin, VelocityHistograms,
    WallProfile,
};
pub use sim::{
    BedBalance, Checkpoint, CheckpointError, Dissipation, GasState, Progress, Results,
    ResultsError, SimError, Simulation, Summary,
};
pub use spec::{Config, SimSpec, SpecError};
