//! The collocation solver for boundary-value problems against problems with exact solutions.

use granhydro_ode::{BvpError, BvpOptions, BvpSystem, solve_bvp};
use std::f64::consts::PI;

/// y'' = -y as (y, y'), y(0) = 0, y(π/2) = 1: y = sin x.
struct Sine;

impl BvpSystem for Sine {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&self, _x: f64, y: &[f64], dy: &mut [f64]) -> bool {
        dy[0] = y[1];
        dy[1] = -y[0];
        true
    }
    fn left_count(&self) -> usize {
        1
    }
    fn left(&self, ya: &[f64], r: &mut [f64]) {
        r[0] = ya[0];
    }
    fn right(&self, yb: &[f64], r: &mut [f64]) {
        r[0] = yb[0] - 1.0;
    }
}

/// Bratu's problem y'' + e^y = 0, y(0) = y(1) = 0, whose lower solution is
/// y = -2 ln[cosh(θ(x - 1/2)/2) / cosh(θ/4)] with θ = √2 cosh(θ/4) (Ascher, Mattheij &
/// Russell, *Numerical Solution of Boundary Value Problems for ODEs*, SIAM 1995, §1.2).
struct Bratu;

impl BvpSystem for Bratu {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&self, _x: f64, y: &[f64], dy: &mut [f64]) -> bool {
        dy[0] = y[1];
        dy[1] = -y[0].exp();
        true
    }
    fn left_count(&self) -> usize {
        1
    }
    fn left(&self, ya: &[f64], r: &mut [f64]) {
        r[0] = ya[0];
    }
    fn right(&self, yb: &[f64], r: &mut [f64]) {
        r[0] = yb[0];
    }
}

/// e y'' + y' = 0, y(0) = 0, y(1) = 1: a boundary layer of width e at x = 0,
/// y = (1 - e^{-x/e})/(1 - e^{-1/e}).
struct Layer(f64);

impl BvpSystem for Layer {
    fn dimension(&self) -> usize {
        2
    }
    fn rhs(&self, _x: f64, y: &[f64], dy: &mut [f64]) -> bool {
        dy[0] = y[1];
        dy[1] = -y[1] / self.0;
        true
    }
    fn left_count(&self) -> usize {
        1
    }
    fn left(&self, ya: &[f64], r: &mut [f64]) {
        r[0] = ya[0];
    }
    fn right(&self, yb: &[f64], r: &mut [f64]) {
        r[0] = yb[0] - 1.0;
    }
}

fn uniform(a: f64, b: f64, nodes: usize) -> Vec<f64> {
    (0..nodes)
        .map(|i| a + (b - a) * i as f64 / (nodes - 1) as f64)
        .collect()
}

fn max_error(sol: &granhydro_ode::BvpSolution, exact: impl Fn(f64) -> f64) -> f64 {
    (0..=400)
        .map(|i| {
            let x = sol.x[0] + (sol.x[sol.x.len() - 1] - sol.x[0]) * i as f64 / 400.0;
            (sol.eval(x)[0] - exact(x)).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_linear_problem_is_solved_to_its_exact_solution() {
    let mesh = uniform(0.0, PI / 2.0, 5);
    let guess = vec![0.0; 10];
    let sol = solve_bvp(&Sine, mesh, guess, BvpOptions::default()).unwrap();
    let err = max_error(&sol, f64::sin);
    assert!(err < 1e-9, "max error {err:e} on {} nodes", sol.x.len());
    assert!(sol.residual <= 1e-8);
    assert!(sol.stats.factorizations >= 1 && sol.stats.rhs_evaluations > 0);
}

#[test]
fn the_discretization_is_of_fourth_order() {
    // a tolerance that never refines: the error on M and 2M intervals
    let loose = BvpOptions {
        tolerance: 1.0,
        ..BvpOptions::default()
    };
    let err = |nodes: usize| {
        let sol = solve_bvp(
            &Sine,
            uniform(0.0, PI / 2.0, nodes),
            vec![0.0; 2 * nodes],
            loose,
        )
        .unwrap();
        assert_eq!(sol.x.len(), nodes);
        max_error(&sol, f64::sin)
    };
    let (coarse, fine) = (err(9), err(17));
    let order = (coarse / fine).log2();
    assert!(
        (3.6..4.4).contains(&order),
        "observed order {order}: {coarse:e} → {fine:e}"
    );
}

#[test]
fn bratus_problem_converges_to_its_lower_solution() {
    let mut theta: f64 = 1.0;
    for _ in 0..200 {
        theta = 2f64.sqrt() * (theta / 4.0).cosh();
    }
    let exact = |x: f64| -2.0 * ((theta * (x - 0.5) / 2.0).cosh() / (theta / 4.0).cosh()).ln();
    let sol = solve_bvp(
        &Bratu,
        uniform(0.0, 1.0, 6),
        vec![0.0; 12],
        BvpOptions::default(),
    )
    .unwrap();
    // the global error stays below the residual tolerance asked for (1e-8)
    let err = max_error(&sol, exact);
    assert!(err < BvpOptions::default().tolerance, "max error {err:e}");
    assert!(
        sol.stats.newton_iterations >= 2,
        "a nonlinear problem takes Newton steps"
    );
}

#[test]
fn a_boundary_layer_is_resolved_by_refinement() {
    let e = 1e-3;
    let exact = |x: f64| (1.0 - (-x / e).exp()) / (1.0 - (-1.0 / e).exp());
    let guess: Vec<f64> = uniform(0.0, 1.0, 11)
        .iter()
        .flat_map(|&x| [x, 1.0])
        .collect();
    let sol = solve_bvp(
        &Layer(e),
        uniform(0.0, 1.0, 11),
        guess,
        BvpOptions::default(),
    )
    .unwrap();
    let err = max_error(&sol, exact);
    assert!(err < 1e-6, "max error {err:e} on {} nodes", sol.x.len());
    assert!(sol.stats.meshes > 1, "the coarse mesh was refined");
    // the nodes crowd into the layer: most of them lie within 20 e of x = 0
    let inside = sol.x.iter().filter(|&&x| x < 20.0 * e).count();
    assert!(
        2 * inside > sol.x.len(),
        "{inside} of {} nodes in the layer",
        sol.x.len()
    );
}

#[test]
fn too_few_nodes_for_a_layer_is_an_error_that_says_so() {
    let options = BvpOptions {
        max_nodes: 40,
        ..BvpOptions::default()
    };
    let guess: Vec<f64> = uniform(0.0, 1.0, 11)
        .iter()
        .flat_map(|&x| [x, 1.0])
        .collect();
    let err = solve_bvp(&Layer(1e-4), uniform(0.0, 1.0, 11), guess, options).unwrap_err();
    assert!(
        matches!(err, BvpError::TooManyNodes { nodes, .. } if nodes > 40),
        "{err}"
    );
    assert!(err.to_string().contains("nodes"), "{err}");
}

#[test]
fn malformed_problems_are_rejected() {
    let bad_mesh = solve_bvp(&Sine, vec![0.0, 0.0], vec![0.0; 4], BvpOptions::default());
    assert!(matches!(bad_mesh, Err(BvpError::InvalidInput(ref m)) if m.contains("increasing")));
    let short_guess = solve_bvp(&Sine, vec![0.0, 1.0], vec![0.0; 3], BvpOptions::default());
    assert!(
        matches!(short_guess, Err(BvpError::InvalidInput(ref m)) if m.contains("4 finite values"))
    );
    let nan_guess = solve_bvp(
        &Sine,
        vec![0.0, 1.0],
        vec![f64::NAN; 4],
        BvpOptions::default(),
    );
    assert!(matches!(nan_guess, Err(BvpError::InvalidInput(_))));
}
