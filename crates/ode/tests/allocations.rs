//! The step loop does not allocate: the number of heap allocations of a solve does not grow with
//! its number of steps (counted by a global allocator wrapper, per thread, so that the test
//! harness's own allocations on other threads are not counted).

use granhydro_ode::nalgebra::{DVector, Dyn, SVector};
use granhydro_ode::problems::Rober;
use granhydro_ode::{Bdf, OdeSystem, Options, Radau5, Solver};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // `try_with`: the thread-local may already be gone while a thread shuts down
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// ROBER as a dynamically sized system.
struct RoberDyn;
impl OdeSystem<Dyn> for RoberDyn {
    fn rhs(&self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        let mut d = SVector::<f64, 3>::zeros();
        Rober.rhs(t, &SVector::<f64, 3>::new(y[0], y[1], y[2]), &mut d);
        dy.copy_from_slice(d.as_slice());
    }
}

/// (allocations on this thread, steps) of one solve.
fn count(solve: impl FnOnce() -> usize) -> (usize, usize) {
    let before = ALLOCATIONS.with(Cell::get);
    let steps = solve();
    (ALLOCATIONS.with(Cell::get) - before, steps)
}

#[test]
fn step_loop_does_not_allocate() {
    let o = Options::with_tolerances(1e-6, 1e-12);
    step_loop_of_does_not_allocate(&Radau5::new(o.clone()));
    step_loop_of_does_not_allocate(&Bdf::new(o));
}

fn step_loop_of_does_not_allocate<M: Solver>(solver: &M) {
    let mut dyn_counts = Vec::new();
    for t_end in [1e-3, 1e11] {
        let (fixed, steps) = count(|| {
            let sol = solver
                .solve(&Rober, 0.0, SVector::<f64, 3>::new(1.0, 0.0, 0.0), t_end)
                .unwrap();
            sol.stats.steps_accepted
        });
        let (dynamic, steps_dyn) = count(|| {
            let sol = solver
                .solve(
                    &RoberDyn,
                    0.0,
                    DVector::from_vec(vec![1.0, 0.0, 0.0]),
                    t_end,
                )
                .unwrap();
            sol.stats.steps_accepted
        });
        println!(
            "{}, t_end {t_end:e}: Const<3> {fixed} allocations in {steps} steps, \
             Dyn {dynamic} allocations in {steps_dyn} steps",
            solver.name()
        );
        // Const<3>: nothing on the heap at all
        assert_eq!(
            fixed, 0,
            "Const<3> solve to {t_end} allocated {fixed} times"
        );
        dyn_counts.push((dynamic, steps_dyn));
    }
    // Dyn: the work vectors and matrices once per solve, however many steps
    let (short, long) = (dyn_counts[0], dyn_counts[1]);
    assert!(long.1 > 10 * short.1, "{dyn_counts:?}");
    assert_eq!(
        short.0, long.0,
        "allocations grew with steps: {dyn_counts:?}"
    );
}
