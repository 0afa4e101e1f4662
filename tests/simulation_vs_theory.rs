//! The event-driven simulation (granhydro-sim) against results it does not share code with:
//! the cooling law of a homogeneous inelastic gas with the closures' cooling rate, an elastic
//! atmosphere over a floor against granhydro's isothermal atmosphere, the study's four bed
//! specs in `examples/sim/`, and the insensitivity of the study bed's profiles to the TC time.
//!
//! Every run has a fixed seed, so each test is deterministic; each comment on a tolerance states
//! how likely a correct simulation would be to fail it by chance. Units: the cube has d = m = 1
//! and a time unit that makes its temperature scale 1; the bed has d = m = g = 1
//! (crates/sim/src/lib.rs, "Units"). The closures' formulas for hard spheres contain no energy
//! scale but T itself (docs/physics/closures.md, introduction: P_c ∝ T^{3/2} at fixed n*), so
//! they hold unchanged in the cube's units with T* = T.

use granhydro_closures::garzo_dufty::GarzoDufty;
use granhydro_closures::{Closure, PairCorrelation, State, closure_by_name};
use granhydro_integrator::{ProfileOptions, isothermal_atmosphere};
use granhydro_lsq::special::chi2_survival;
use granhydro_sim::spec::Geometry;
use granhydro_sim::{Profiles, Results, SimSpec, Simulation, reference};
use std::f64::consts::PI;
use std::time::Instant;

// ---------------------------------------------------------------------------------------------
// Shared statistics
// ---------------------------------------------------------------------------------------------

/// Least-squares straight line y = a + b x through the points: (a, b).
fn fit_line(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let b = sxy / sxx;
    (my - b * mx, b)
}

/// Mean and standard error of the mean.
fn mean_and_error(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let ss: f64 = xs.iter().map(|x| (x - mean) * (x - mean)).sum();
    (mean, (ss / (n * (n - 1.0))).sqrt())
}

/// A residual (x − y)/σ whose σ comes from (Gaussian) block averages with ν degrees of freedom
/// is Student-t distributed, E[t²] = ν/(ν − 2) rather than 1 (Student, Biometrika 6, 1 (1908)).
/// This is t² rescaled to unit mean, so that a sum of them can be referred to χ².
fn unit_mean_t_squared(t: f64, dof: f64) -> f64 {
    t * t * (dof - 2.0) / dof
}

/// Welch–Satterthwaite degrees of freedom of the error √(e1² + e2²) of a difference of two
/// block estimates with ν1 and ν2 degrees of freedom (Welch, Biometrika 34, 28 (1947)).
fn welch_dof(e1: f64, nu1: f64, e2: f64, nu2: f64) -> f64 {
    let (v1, v2) = (e1 * e1, e2 * e2);
    (v1 + v2).powi(2) / (v1 * v1 / nu1 + v2 * v2 / nu2)
}

/// A χ² comparison over bins: the sum of the rescaled t², the number of bins and the largest
/// |t|.
#[derive(Debug)]
struct ChiSquare {
    sum: f64,
    bins: usize,
    worst: f64,
}

impl ChiSquare {
    fn new() -> ChiSquare {
        ChiSquare {
            sum: 0.0,
            bins: 0,
            worst: 0.0,
        }
    }

    /// Adds one bin with residual t and ν degrees of freedom in its error.
    fn add(&mut self, t: f64, dof: f64) {
        self.sum += unit_mean_t_squared(t, dof);
        self.bins += 1;
        self.worst = self.worst.max(t.abs());
    }

    /// P(χ²_{k − constraints} ≥ sum).
    fn p_value(&self, constraints: usize) -> f64 {
        chi2_survival(self.sum, self.bins - constraints)
    }
}

// ---------------------------------------------------------------------------------------------
// 1. Homogeneous cooling: Haff's law with the Garzó–Dufty and BDKS cooling rates
// ---------------------------------------------------------------------------------------------

const HAFF_RESTITUTION: f64 = 0.9;
const HAFF_PACKING: f64 = 0.05;
const HAFF_GRAINS: usize = 8000;
const HAFF_SEEDS: [u64; 6] = [11, 12, 13, 14, 15, 16];
/// End of the transient from the initial Maxwellian on a lattice to the homogeneous cooling
/// state (about 3.8 collisions per grain at ω ≈ 0.77 per time unit).
const HAFF_FIT_START: f64 = 5.0;
/// End of the fit: T has fallen to about T0/3.9, after about 21 collisions per grain.
const HAFF_FIT_END: f64 = 40.0;
/// Cells per edge for the density-variance homogeneity check (512 cells, ~16 grains each).
const HOMOGENEITY_CELLS: usize = 8;

/// The cooling rates ζ0 = 2 P_c/(3 n T) at T = 1 (the initial temperature of the cube) and
/// n* = 6φ/π: (Garzó–Dufty with Carnahan–Starling χ, BDKS × χ, the Maxwellian Haff rate
/// without Sonine correction, χ, the Sonine coefficient c).
fn haff_theory(restitution: f64) -> (f64, f64, f64, f64, f64) {
    let cs: PairCorrelation = "carnahan-starling".parse().expect("registered");
    let chi = cs.chi(HAFF_PACKING);
    let n = 6.0 * HAFF_PACKING / PI;
    let state = State::new(n, 1.0);
    let rate = |closure: &dyn Closure| {
        2.0 * closure.coefficients(state).expect("valid state").pc / (3.0 * n)
    };
    let gd = closure_by_name("garzo-dufty", Some(restitution), Some(cs)).expect("closure");
    let bdks = closure_by_name("brey-dufty-kim-santos", Some(restitution), None).expect("closure");
    // the elastic-enskog closure at ε < 1 carries the plain Haff loss 2√π(1 − ε²)χ n² T^{3/2}
    let haff = closure_by_name("elastic-enskog", Some(restitution), Some(cs)).expect("closure");
    let c = GarzoDufty::sonine_coefficient(restitution);
    (
        rate(gd.as_ref()),
        chi * rate(bdks.as_ref()),
        rate(haff.as_ref()),
        chi,
        c,
    )
}

/// Variance over mean of the grain counts in `cells`³ equal cells of the periodic cube.
/// A homogeneous hard-sphere gas gives the structure factor S(0) = (1 − φ)⁴/(1 + 4φ + 4φ² − 4φ³
/// + φ⁴) (Carnahan–Starling compressibility, 0.67 at φ = 0.05), an ideal gas 1, clusters more.
fn count_variance_ratio(sim: &Simulation, width: f64, cells: usize) -> f64 {
    let mut counts = vec![0.0; cells.pow(3)];
    for g in sim.grains() {
        let k = g
            .position
            .map(|x| ((x.rem_euclid(width) / width * cells as f64) as usize).min(cells - 1));
        counts[(k[0] * cells + k[1]) * cells + k[2]] += 1.0;
    }
    let m = counts.len() as f64;
    let mean = counts.iter().sum::<f64>() / m;
    let var = counts.iter().map(|c| (c - mean) * (c - mean)).sum::<f64>() / (m - 1.0);
    var / mean
}

/// One cooling run: (fitted ζ0, count-variance ratios at the fit's start, middle and end,
/// collisions per grain, final T, box width).
fn cooling_run(seed: u64) -> (f64, Vec<f64>, f64, f64, f64) {
    let mut spec = reference::elastic_cube(HAFF_GRAINS, HAFF_PACKING, 0.0, HAFF_FIT_END, seed);
    spec.restitution = HAFF_RESTITUTION;
    spec.run.sample_interval = Some(0.25);
    let mut sim = Simulation::new(&spec).expect("valid spec");
    let Geometry::Cube { width } = sim.config().geometry else {
        panic!("a cube")
    };
    let mut ratios = Vec::new();
    let half = 0.5 * (HAFF_FIT_END - HAFF_FIT_START);
    for step in [HAFF_FIT_START, half, half] {
        sim.run_for(step, None).expect("run");
        ratios.push(count_variance_ratio(&sim, width, HOMOGENEITY_CELLS));
    }
    let r = sim.results().expect("measured");
    // Haff's law T = T0/(1 + ζ0 t/2)² with ζ ∝ T^{1/2} makes 1/√T = (1 + ζ0 t/2)/√T0 linear
    // in t with slope ζ0/(2√T0), whatever the origin of the fit; T0 = 1 here.
    let points: Vec<(f64, f64)> = r
        .series
        .iter()
        .filter(|p| p.time >= HAFF_FIT_START - 1e-9)
        .map(|p| (p.time, 1.0 / p.temperature.sqrt()))
        .collect();
    let (_, slope) = fit_line(&points);
    let per_grain = 2.0 * r.summary.collisions.grain as f64 / HAFF_GRAINS as f64;
    let last = r.series.last().expect("samples").temperature;
    (2.0 * slope, ratios, per_grain, last, width)
}

/// Haff's law for a homogeneous cooling gas (P. K. Haff, J. Fluid Mech. 134, 401 (1983);
/// N. V. Brilliantov & T. Pöschel, *Kinetic Theory of Granular Gases*, Oxford 2004):
/// (3/2) n dT/dt = −P_c, i.e. dT/dt = −ζ T with ζ = 2 P_c/(3 n T) ∝ T^{1/2}, so
/// T(t) = T0/(1 + ζ0 t/2)². P_c from the closures: Garzó–Dufty (Phys. Rev. E 59, 5895 (1999),
/// the cooling rate ζ* = (5/12) χ (1 − ε²)(1 + 3c/32) with the first Sonine coefficient c of
/// their eq. (7.5) as recorded in docs/physics/closures.md §1.1 — the equation number is the
/// crate's pointer, not re-verified against the paper) and Brey–Dufty–Kim–Santos (Phys. Rev. E 58,
/// 4638 (1998), its n* → 0 limit, closures.md §1.4) times the Enskog factor χ(φ), both at the
/// Carnahan–Starling contact value of the simulated φ.
///
/// Tolerance 3 %: six seeds of 8000 grains give the mean ζ0 with a standard error of 0.15 %
/// (the seeds scatter by 0.4 %; the error is asserted below 0.5 %), so a correct simulation
/// misses 3 % by chance with probability far below 1e-9 (20 σ); the tolerance is there for the
/// theory: the first Sonine truncation (a₃ and beyond), molecular chaos at φ = 0.05 and O(1/N)
/// terms. Measured: ζ0 = 0.04848 ± 0.00007 against 0.04863 (GD = BDKS × χ), −0.3 ± 0.15 %; the
/// Maxwellian Haff rate without the Sonine factor, 0.04876, lies 0.6 % above the simulation.
///
/// Homogeneity, the condition for Haff's law: (i) the box is smaller than the shortest
/// unstable shear wavelength L_c = 2π (2ν/ζ0)^{1/2} (Goldhirsch & Zanetti, Phys. Rev. Lett. 70,
/// 1619 (1993): u/√T grows as exp[(ζ0/2 − ν k²) t]), with the dilute kinematic viscosity
/// ν = η0/(m n), η0 = (5/16)(m T/π)^{1/2}/d² (closures.md §0; Enskog's η at φ = 0.05 is ~7 %
/// larger, which only raises L_c), so no mode can grow; (ii) the run stops after ~21 collisions
/// per grain; (iii) measured: the variance/mean of the counts in 512 cells stays near the
/// hard-sphere S(0) = 0.67 (0.65–0.87 over the six seeds and three times; sampling error
/// ≈ 0.045 each) and is required below the ideal-gas value 1, about 5 σ above the typical value;
/// a cluster would push it above 1.
#[test]
fn homogeneous_cooling_follows_haff_with_the_closures_cooling_rate() {
    let clock = Instant::now();
    let (zeta_gd, zeta_bdks, zeta_haff, chi, c) = haff_theory(HAFF_RESTITUTION);
    let mut rates = Vec::new();
    for seed in HAFF_SEEDS {
        let (rate, ratios, per_grain, last, width) = cooling_run(seed);
        println!(
            "seed {seed}: ζ0 = {rate:.5} ({:+.3} % vs GD), count variance/mean {ratios:.3?}, \
             {per_grain:.1} collisions per grain, T(t_end) = {last:.4}, L = {width:.2} d",
            100.0 * (rate / zeta_gd - 1.0)
        );
        assert!(
            ratios.iter().all(|&r| r < 1.0),
            "seed {seed}: density fluctuations {ratios:?} exceed an ideal gas's: clustering"
        );
        let nu = 5.0 / 16.0 / PI.sqrt() / (6.0 * HAFF_PACKING / PI);
        let critical = 2.0 * PI * (2.0 * nu / zeta_gd).sqrt();
        assert!(width < critical, "L = {width} ≥ L_c = {critical}");
        rates.push(rate);
    }
    let (zeta, error) = mean_and_error(&rates);
    println!(
        "ζ0: simulation {zeta:.5} ± {error:.5}; Garzó–Dufty {zeta_gd:.5}, BDKS × χ {zeta_bdks:.5}, \
         Maxwellian Haff {zeta_haff:.5} (χ = {chi:.5}, c = {c:.5}, 1 + 3c/32 = {:.5}); \
         simulation/GD = {:.4} ± {:.4}; {:.1} s",
        1.0 + 3.0 * c / 32.0,
        zeta / zeta_gd,
        error / zeta_gd,
        clock.elapsed().as_secs_f64()
    );
    assert!(error / zeta < 5e-3, "the fit is too noisy: ±{error}");
    for (name, theory) in [("Garzó–Dufty", zeta_gd), ("BDKS × χ", zeta_bdks)] {
        let rel = zeta / theory - 1.0;
        assert!(
            rel.abs() < 0.03,
            "{name}: ζ0 {zeta} vs {theory} ({rel:+.4})"
        );
    }
}

/// The closures' cooling rates among themselves (no simulation): Garzó–Dufty is BDKS times χ
/// exactly, both carry the same first Sonine factor 1 + 3c/32 over the Maxwellian Haff loss
/// (docs/physics/closures.md §0, §1.1, §1.4), and in the elastic limit c → 0 and P_c → 0.
#[test]
fn cooling_rates_of_the_closures_differ_by_chi_and_the_sonine_factor() {
    let (zeta_gd, zeta_bdks, zeta_haff, _, c) = haff_theory(HAFF_RESTITUTION);
    println!(
        "ε = {HAFF_RESTITUTION}: ζ0 GD = {zeta_gd:.7}, BDKS × χ = {zeta_bdks:.7}, Haff = \
         {zeta_haff:.7}; GD/Haff = {:.7} = 1 + 3c/32 with c = {c:.6}",
        zeta_gd / zeta_haff
    );
    assert!((zeta_gd / zeta_bdks - 1.0).abs() < 1e-12);
    assert!((zeta_gd / zeta_haff - (1.0 + 3.0 * c / 32.0)).abs() < 1e-12);
    assert!(c < 0.0 && (1.0 + 3.0 * c / 32.0 - 0.99727).abs() < 1e-5);
    // towards ε = 1 the Sonine term vanishes like 1 − ε, and with it the difference
    let mut previous = f64::INFINITY;
    for e in [0.99, 0.999, 0.9999] {
        let (gd, bdks, haff, _, c) = haff_theory(e);
        let gap = (gd / haff - 1.0).abs();
        println!("ε = {e}: GD {gd:.6e}, BDKS × χ {bdks:.6e}, Haff {haff:.6e}, c = {c:.3e}");
        assert!(gap < previous && gap < 0.2 * (1.0 - e));
        previous = gap;
    }
    let (gd, bdks, haff, _, c) = haff_theory(1.0);
    assert_eq!((gd, bdks, haff, c), (0.0, 0.0, 0.0, 0.0));
}

// ---------------------------------------------------------------------------------------------
// 2. Elastic atmosphere over a static floor: granhydro's isothermal atmosphere
// ---------------------------------------------------------------------------------------------

const ATMOSPHERE_GRAINS: usize = 283;
/// Width of the periodic box, d: n_A* = N/W² = 2.339.
const ATMOSPHERE_WIDTH: f64 = 11.0;
/// The wall layer left out of the profile comparison, in theory heights (d above the lowest
/// centre height): the hard floor's pair correlations reach one diameter, and the first bin edge
/// above that is at 1.5 (bins of 2 d with edges at multiples of 2 in the simulation's heights).
const WALL_LAYER: f64 = 1.5;
/// Bin width, d. Narrower bins (0.5 d, 116 bins) gave χ² a spread about 1.7 times the nominal
/// one over ten seeds: slow fluctuations of the whole atmosphere make neighbouring bins' errors
/// correlated, and with fewer bins a common mode counts less against the sum.
const ATMOSPHERE_BIN: f64 = 2.0;
const ATMOSPHERE_BLOCKS: usize = 50;
/// Bins are compared up to where the theory's density falls to this fraction of the floor's
/// (about three scale heights, where every bin still holds several grains on average).
const ATMOSPHERE_TOP_FRACTION: f64 = 0.05;

/// The elastic atmosphere's spec: N grains of d = 1 mm in the periodic box over a static floor,
/// every restitution 1, started hot enough (29 m g d) to settle near T* = 17 — scale height
/// 17 d, floor solid fraction ≈ 0.057, where the Enskog equation of state changes the floor
/// density by a quarter — with 3 s (297 time units) of warm-up, 40 s (3960) measured.
fn atmosphere_spec(seed: u64) -> SimSpec {
    let text = format!(
        "particles = {ATMOSPHERE_GRAINS}\ngrain_diameter_mm = 1.0\nrestitution = 1.0\n\
         [container]\nbox = \"periodic\"\nwidth = {ATMOSPHERE_WIDTH:?}\n\
         [floor]\nwaveform = \"static\"\nrestitution = 1.0\n\
         [run]\nwarmup_s = 3.0\nduration_s = 40.0\nbin_width = {ATMOSPHERE_BIN:?}\n\
         seed = {seed}\ninitial_temperature = 29.0\nblocks = {ATMOSPHERE_BLOCKS}\n"
    );
    SimSpec::from_toml_str(&text).expect("a valid spec")
}

/// Time average of the sampled temperature over the measuring window and its error from
/// batch means over the blocks' lengths.
fn window_temperature(r: &Results) -> (f64, f64) {
    let start = r.summary.simulated_time - r.summary.measured_time;
    let t: Vec<f64> = r
        .series
        .iter()
        .filter(|p| p.time >= start)
        .map(|p| p.temperature)
        .collect();
    let per_block = t.len() / ATMOSPHERE_BLOCKS;
    let batches: Vec<f64> = t
        .chunks_exact(per_block)
        .map(|c| c.iter().sum::<f64>() / c.len() as f64)
        .collect();
    (
        t.iter().sum::<f64>() / t.len() as f64,
        mean_and_error(&batches).1,
    )
}

/// Column mass (grains per d² above) of a theory profile at height z ≥ 0, 0 above its top.
fn column_mass(profile: &granhydro_integrator::Profile, z: f64) -> f64 {
    profile.at_height(z).map_or(0.0, |p| p.column_mass)
}

/// Factors of T at which a model is evaluated: T itself, and T(1 ± 1 %) for the derivative
/// that carries the error of the mean T into the theory.
const T_STEPS: [f64; 3] = [1.0, 1.01, 0.99];

/// A density model of theory heights: the bin average over [lo, lo + width] at T × T_STEPS[j].
type DensityModel<'a> = &'a dyn Fn(f64, f64, usize) -> f64;

/// Whether bin k of `p` is compared: above the wall layer and with the model's density at
/// least `top`; its lower edge in theory heights (centre heights above the lowest one,
/// z_sim − 1/2).
fn compared_bin(p: &Profiles, k: usize, model: DensityModel, top: f64) -> Option<f64> {
    let lo = p.z[k] - 0.5 * p.bin_width - 0.5;
    (lo >= WALL_LAYER - 1e-9 && model(lo, p.bin_width, 0) >= top).then_some(lo)
}

/// χ² of the simulated n(z) against `model` over the compared bins; the error of the mean T,
/// `t_err`, propagated through the model, adds in quadrature to each bin's block error.
fn density_chi2(p: &Profiles, model: DensityModel, t: f64, t_err: f64, top: f64) -> ChiSquare {
    let dof = p.blocks as f64 - 1.0;
    let mut chi2 = ChiSquare::new();
    for k in 0..p.z.len() {
        let Some(lo) = compared_bin(p, k, model, top) else {
            continue;
        };
        let w = p.bin_width;
        let slope = (model(lo, w, 1) - model(lo, w, 2)) / ((T_STEPS[1] - T_STEPS[2]) * t);
        let err = p.n_err[k].expect("block errors").hypot(slope * t_err);
        chi2.add((p.n[k] - model(lo, w, 0)) / err, dof);
    }
    chi2
}

/// χ² of T(z) against the uniform T over the bins `density_chi2` compares (block errors and
/// the error of the mean T in quadrature).
fn temperature_chi2(p: &Profiles, t: f64, t_err: f64, model: DensityModel, top: f64) -> ChiSquare {
    let dof = p.blocks as f64 - 1.0;
    let mut chi2 = ChiSquare::new();
    for k in 0..p.z.len() {
        if compared_bin(p, k, model, top).is_some() {
            let (tk, ek) = (p.t[k].expect("visited"), p.t_err[k].expect("blocks"));
            chi2.add((tk - t) / ek.hypot(t_err), dof);
        }
    }
    chi2
}

/// The bin average of the isothermal atmosphere `profile` placed with its floor at theory
/// height `base`: (s(lo) − s(lo + w))/w in column mass s.
fn atmosphere_bin(profile: &granhydro_integrator::Profile, base: f64, lo: f64, w: f64) -> f64 {
    (column_mass(profile, lo - base) - column_mass(profile, lo + w - base)) / w
}

/// The elastic-Enskog isothermal atmospheres (granhydro-integrator) of area density `mass` at
/// T × T_STEPS.
fn enskog_atmospheres(mass: f64, temperature: f64) -> Vec<granhydro_integrator::Profile> {
    let closure = closure_by_name("elastic-enskog", Some(1.0), None).expect("closure");
    T_STEPS
        .iter()
        .map(|f| {
            isothermal_atmosphere(
                closure.as_ref(),
                mass,
                f * temperature,
                &ProfileOptions::default(),
            )
            .expect("atmosphere")
        })
        .collect()
}

/// Elastic hard spheres in gravity over a static floor in a box with periodic sides against
/// granhydro's isothermal atmosphere (docs/physics/model.md §4.3: n0 f(n0) = n_A/T at the floor
/// and z = T ∫ (f + n f')/n dn, with the elastic-Enskog f = 1 + 4φχ and Carnahan–Starling χ),
/// at the simulation's time-averaged T. Heights: the simulation's are centre heights above the
/// floor surface (a resting grain at 1/2), the theory's start at the lowest centre height, so
/// z_theory = z_sim − 1/2. Periodic sides: no side wall, n_A* = N/W² exactly.
///
/// What the comparison meets: the theory is local (hydrostatics with the bulk equation of
/// state) and has no wall layer, but
/// at a hard floor the density at contact is n_A/T (the contact theorem: the floor carries the
/// weight, p = n(contact) T) instead of the theory's n0 = n_A/(T f(n0)), and the layer within one
/// diameter holds an excess Γ of grains over the local theory. To first order in density
/// n(z)/n0 = 1 + n0 V(z), V(z) = π(1 − z)²(2 + z)/3 the part of the exclusion sphere cut off by
/// the floor, so Γ = n0² ∫₀¹ V dz = π n0²/4 ≈ 0.009 here, 0.4 % of n_A. The grains above the
/// layer then form the theory's atmosphere of column mass s_c = n_A − (the layer's grains), not
/// n_A: that comparison is asserted (s_c counted in the simulation, theory floor at the layer's
/// top), and the layer's excess against π n0²/4. The comparison with n_A itself is printed; the
/// 0.4 % offset raises its χ² (from 40 to 62 over 29 bins for seed 1).
///
/// Tolerances and confidence: bins with block errors (50 blocks of 79 time units, several
/// relaxation times of the atmosphere: batch means of the grain fractions above 0.5–3 scale
/// heights plateau by 10–30 units), the error of the mean T propagated into the theory; χ² from
/// t² rescaled to unit mean for the blocks' 49 degrees of freedom, about 29 bins up to three
/// scale heights. Required: p ≥ 1e-3 for n(z) (one constraint: s_c) and for T(z) = T. Twelve
/// seeds (1–12) gave p from 3.0e-3 to 0.95 for n(z) and from 4.0e-3 to 0.99 for T(z): the χ²
/// spread is about 1.2 times the nominal one (bin errors are not quite independent), so a
/// correct simulation fails one of the two with a probability of a few per mille to 1 % per
/// seed rather than 2e-3 (none of the 24 failed); seed 1 (p = 0.06 and 0.63) is the one asserted. Γ within ±50 % of π n0²/4: the twelve
/// seeds gave 0.73–1.01 of it (the estimate lacks the O(n0³) and density-gradient terms). The
/// ideal-gas barometric profile with the same s_c and T must fail (p < 1e-10), so the check does
/// see the Enskog equation of state (it changes the floor density by a quarter). The
/// comparison with n_A = N/W² gave p from 2.7e-4 to 0.33 over the twelve seeds, below 1e-3 for
/// two (seeds 1 and 10).
#[test]
fn elastic_atmosphere_matches_the_isothermal_enskog_atmosphere() {
    let clock = Instant::now();
    let mut sim = Simulation::new(&atmosphere_spec(1)).expect("valid spec");
    sim.run_to_end(None).expect("run");
    let r = sim.results().expect("measured");
    let p = r.profiles.clone().expect("profiles");
    let (t, t_err) = window_temperature(&r);
    let n_a = ATMOSPHERE_GRAINS as f64 / p.area;
    assert!((p.area - ATMOSPHERE_WIDTH * ATMOSPHERE_WIDTH).abs() < 1e-12);
    // the simulation's column mass above the wall layer
    let wall_mass: f64 = (0..p.z.len())
        .filter(|&k| p.z[k] - 0.5 * p.bin_width - 0.5 < WALL_LAYER - 1e-9)
        .map(|k| p.n[k] * p.bin_width)
        .sum();
    let s_c = n_a - wall_mass;
    let full = enskog_atmospheres(n_a, t);
    let above = enskog_atmospheres(s_c, t);
    let n0 = full[0].summary.bottom_density;
    let top = ATMOSPHERE_TOP_FRACTION * n0;
    let local = |lo, w, j: usize| atmosphere_bin(&above[j], WALL_LAYER, lo, w);
    let literal = |lo, w, j: usize| atmosphere_bin(&full[j], 0.0, lo, w);
    // the ideal gas's atmosphere of the same column mass: n = (s_c/T) exp(−(z − z_c)/T)
    let ideal = |lo: f64, w: f64, j: usize| {
        let (t, z) = (T_STEPS[j] * t, lo - WALL_LAYER);
        s_c * ((-z / t).exp() - (-(z + w) / t).exp()) / w
    };
    let temperature = temperature_chi2(&p, t, t_err, &local, top);
    let [local, literal, ideal] = [&local as DensityModel, &literal, &ideal]
        .map(|model| density_chi2(&p, model, t, t_err, top));
    let gamma = column_mass(&full[0], WALL_LAYER) - s_c;
    let estimate = PI * n0 * n0 / 4.0;
    println!(
        "T* = {t:.4} ± {t_err:.4}, n_A* = {n_a:.4}, theory n0 = {n0:.4} (φ0 = {:.4}; an ideal \
         gas would have n_A/T = {:.4})",
        PI / 6.0 * n0,
        n_a / t,
    );
    println!(
        "wall layer excess Γ = {gamma:.5} vs π n0²/4 = {estimate:.5} (ratio {:.3}); s_c = {s_c:.4}",
        gamma / estimate
    );
    for (name, c, constraints) in [
        ("n(z), column mass s_c above the wall layer", &local, 1),
        (
            "n(z), n_A = N/W² (no wall layer in the theory)",
            &literal,
            0,
        ),
        ("n(z), ideal-gas barometric with s_c", &ideal, 1),
        ("T(z) = T*", &temperature, 0),
    ] {
        println!(
            "{name}: χ² = {:.1} over {} bins, p = {:.3e}, largest |t| = {:.2}",
            c.sum,
            c.bins,
            c.p_value(constraints),
            c.worst
        );
    }
    println!("{:.1} s", clock.elapsed().as_secs_f64());
    assert!(local.bins > 20, "{} bins", local.bins);
    assert!(local.p_value(1) >= 1e-3, "n(z): {local:?}");
    assert!(temperature.p_value(0) >= 1e-3, "T(z): {temperature:?}");
    assert!(
        (gamma / estimate - 1.0).abs() < 0.5,
        "Γ = {gamma} vs {estimate}"
    );
    assert!(
        ideal.p_value(1) < 1e-10,
        "the ideal gas is not rejected: {ideal:?}"
    );
}

// ---------------------------------------------------------------------------------------------
// 3. The study's four beds as simulation specs
// ---------------------------------------------------------------------------------------------

/// examples/sim/NAME.toml: the four beds of the study (Huan et al. 2004), (file, N, Γ).
const STUDY_SPECS: [(&str, usize, f64); 4] = [
    ("n45g15.toml", 45, 15.0),
    ("n60g15.toml", 60, 15.0),
    ("n80g15.toml", 80, 15.0),
    ("n60g18.toml", 60, 18.0),
];

/// Every spec in examples/sim/ parses, validates to the study's bed (50 Hz sine floor, A = Γ g/ω²,
/// d = 1.84 mm, 9 mm tube with the 8.7 mm density diameter, ε = 0.87, ε_w = ε_sw = 0.9, 5 s +
/// 60 s, bins 0.27 d, seed 1, t_c = 2.5 µs) and runs for 0.2 s of simulated time.
#[test]
fn the_study_bed_specs_in_examples_sim_validate_and_run() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/sim");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .expect("examples/sim")
        .map(|e| e.expect("entry").file_name().into_string().expect("UTF-8"))
        .filter(|name| name.ends_with(".toml"))
        .collect();
    files.sort();
    let mut expected: Vec<&str> = STUDY_SPECS.iter().map(|s| s.0).collect();
    expected.sort();
    assert_eq!(files, expected, "the specs in examples/sim/");
    for (file, grains, gamma) in STUDY_SPECS {
        let text = std::fs::read_to_string(format!("{dir}/{file}")).expect("readable");
        let spec = SimSpec::from_toml_str(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
        let config = spec.validate().unwrap_or_else(|e| panic!("{file}: {e}"));
        let units = config.units.expect("a bed");
        assert_eq!(
            (config.particles, config.restitution),
            (grains, 0.87),
            "{file}"
        );
        assert!((units.length_mm - 1.84).abs() < 1e-12 && units.mass_mg == Some(4.98));
        let Geometry::Bed {
            side,
            waveform,
            floor_restitution,
            density_diameter,
            ..
        } = config.geometry
        else {
            panic!("{file}: not a bed")
        };
        let tube = granhydro_sim::spec::Side::Tube {
            diameter: 9.0 / 1.84,
            restitution: 0.9,
        };
        assert_eq!((side, floor_restitution), (tube, 0.9), "{file}");
        assert_eq!(density_diameter, Some(8.7 / 1.84), "{file}");
        let granhydro_sim::walls::Waveform::Sine {
            amplitude,
            angular_frequency,
        } = waveform
        else {
            panic!("{file}: not a sine floor")
        };
        // ω* = 2π f (d/g)^{1/2} and Γ = A* ω*² in the bed's units
        assert!((angular_frequency - 2.0 * PI * 50.0 * units.time_s).abs() < 1e-12);
        assert!(
            (amplitude * angular_frequency.powi(2) - gamma).abs() < 1e-9,
            "{file}"
        );
        let run = config.run;
        assert!((run.warmup * units.time_s - 5.0).abs() < 1e-9, "{file}");
        assert!((run.duration * units.time_s - 60.0).abs() < 1e-9, "{file}");
        assert_eq!((run.bin_width, run.seed), (0.27, 1), "{file}");
        let tc = run.collapse_time.expect("TC on") * units.time_s;
        assert!((tc - 2.5e-6).abs() < 1e-15, "{file}: t_c = {tc}");
        let mut sim = Simulation::new(&spec).expect("placed");
        sim.run_for(0.2 / units.time_s, None)
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        let events = sim.event_counts();
        println!("{file}: {} collisions in 0.2 s", events.collisions);
        assert!(events.collisions > 10 * grains as u64, "{file}: {events:?}");
        assert!(sim.energy().is_finite());
        assert!(
            sim.grains()
                .iter()
                .all(|g| g.position[2] > 0.5 - amplitude - 1e-9)
        );
    }
}

// ---------------------------------------------------------------------------------------------
// 4. The study bed's profiles do not depend on a small TC time
// ---------------------------------------------------------------------------------------------

/// Blocks of the TC comparison's runs (1.5 s each).
const TC_BLOCKS: usize = 40;
/// Bins compared: both runs' density at least this (per d³), so that T and the block errors
/// rest on many grain-samples in every block.
const TC_MIN_DENSITY: f64 = 0.01;

/// The N = 60, Γ = 15 bed of examples/sim/ with the TC time `tc_s` (s): (profiles, TC
/// activations as a fraction of the collisions).
fn study_bed_profiles(tc_s: f64) -> (Profiles, f64) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/sim/n60g15.toml");
    let text = std::fs::read_to_string(path).expect("readable");
    let mut spec = SimSpec::from_toml_str(&text).expect("a spec");
    spec.run.tc_s = Some(tc_s);
    spec.run.blocks = Some(TC_BLOCKS);
    let mut sim = Simulation::new(&spec).expect("valid spec");
    sim.run_to_end(None).expect("run");
    let r = sim.results().expect("measured");
    let (tc, bed) = (r.summary.tc, r.summary.bed.expect("a bed"));
    let d = r.summary.dissipation;
    println!(
        "t_c = {tc_s:e} s: {} collisions, TC made {} grain and {} wall collisions elastic \
         (fraction {:.4}); q0* = {:.3}, dissipation grain {:.2}, side wall {:.2}, floor {:.2}",
        r.summary.collisions.total,
        tc.grain,
        tc.wall,
        tc.fraction.unwrap_or(0.0),
        bed.heat_input,
        d.grain,
        d.side_wall,
        d.floor
    );
    (r.profiles.expect("profiles"), tc.fraction.unwrap_or(0.0))
}

/// χ² of two profiles' values against each other over the bins both resolve, with combined
/// block errors and Welch's degrees of freedom.
fn profile_difference(
    a: &Profiles,
    b: &Profiles,
    value: fn(&Profiles, usize) -> Option<(f64, f64)>,
) -> ChiSquare {
    let nu = |p: &Profiles| p.blocks as f64 - 1.0;
    let mut chi2 = ChiSquare::new();
    for k in 0..a.z.len().min(b.z.len()) {
        assert_eq!(a.z[k], b.z[k], "the same bins");
        if a.n[k] < TC_MIN_DENSITY || b.n[k] < TC_MIN_DENSITY {
            continue;
        }
        let ((x, ex), (y, ey)) = (
            value(a, k).expect("resolved"),
            value(b, k).expect("resolved"),
        );
        chi2.add((x - y) / ex.hypot(ey), welch_dof(ex, nu(a), ey, nu(b)));
    }
    chi2
}

/// The study's N = 60, Γ = 15 bed (examples/sim/n60g15.toml: 5 s warm-up, 60 s measured, seed 1)
/// at three TC times. The TC rule (Luding & McNamara, Granular Matter 1, 113 (1998)) makes a
/// collision elastic if a grain collided less than t_c before; for a t_c short enough the
/// profiles must not notice it. The runs with different t_c decorrelate within the warm-up (the
/// first TC decision that differs changes the trajectory), so their errors add in quadrature.
///
/// Finding: a t_c of 10 µs (the sim's first default) is not short enough. Against 2.5 µs its T(z)
/// is 2–4 % higher from z ≈ 4 d up (χ² = 162 over 58 bins, p ≈ 1e-11; n(z): p ≈ 3e-4, the dilute
/// top 10–20 % denser); 10 µs against 5 µs gave p = 5e-3 for T(z). From 2.5 µs down the profiles
/// agree: 2.5 against 0.625 µs p = 0.55 (n) and 0.31 (T), 0.625 against 0.156 µs p = 0.48 and
/// 0.89 — but shorter t_c costs collisions (1.1, 1.5, 2.9 and 8.5 million for 10, 2.5, 0.625,
/// 0.156 µs), nearly all at the walls. So the default is now 2.5 µs: what is asserted is the
/// default against a quarter of it; 10 µs against the default is printed.
///
/// Required: χ² of n(z) and of T(z) over the bins with n ≥ 0.01 in both runs, p ≥ 1e-3 each (χ²
/// from t² rescaled to unit mean with Welch's degrees of freedom for the two 40-block errors; a
/// false failure of either has probability about 2e-3 if the bins are independent).
#[test]
fn study_bed_profiles_do_not_depend_on_a_small_tc_time() {
    let clock = Instant::now();
    let tc = granhydro_sim::spec::DEFAULT_TC_S;
    let (default, _) = study_bed_profiles(tc);
    let (quarter, _) = study_bed_profiles(0.25 * tc);
    let (first_default, _) = study_bed_profiles(1e-5);
    let density = |p: &Profiles, k: usize| Some((p.n[k], p.n_err[k]?));
    let temperature = |p: &Profiles, k: usize| Some((p.t[k]?, p.t_err[k]?));
    let small = [
        profile_difference(&default, &quarter, density),
        profile_difference(&default, &quarter, temperature),
    ];
    let large = [
        profile_difference(&first_default, &default, density),
        profile_difference(&first_default, &default, temperature),
    ];
    for (pair, results) in [("2.5 vs 0.625 µs", &small), ("10 vs 2.5 µs", &large)] {
        for (name, c) in ["n(z)", "T(z)"].iter().zip(results) {
            println!(
                "{pair}, {name}: χ² = {:.1} over {} bins, p = {:.3e}, largest |t| = {:.2}",
                c.sum,
                c.bins,
                c.p_value(0),
                c.worst
            );
        }
    }
    println!("{:.1} s", clock.elapsed().as_secs_f64());
    for (name, c) in ["n(z)", "T(z)"].iter().zip(&small) {
        assert!(c.bins > 40, "{name}: {c:?}");
        assert!(
            c.p_value(0) >= 1e-3,
            "{name} depends on t_c at or below the default {tc} s: {c:?}"
        );
    }
}
