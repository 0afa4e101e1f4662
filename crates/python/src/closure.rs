//! `granhydro.Closure` and `granhydro.closures()`: the registered kinetic-theory closures,
//! built by name with their parameters, evaluated over numpy arrays.

use crate::convert::{contiguous, read_only, to_json, to_py};
use crate::errors::{closure_error, closure_error_in, guarded, internal};
use crate::interrupt::{Stop, interruptible};
use granhydro_closures::{Closure, State, closure_from_json, closure_from_parameters, registered};
use granhydro_text::short_number;
use numpy::PyReadonlyArrayDyn;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use serde_json::{Map, Value};
use std::sync::Arc;

/// A kinetic-theory closure: the equation of state p = n T f(n), the collisional cooling
/// rate P_c, the thermal conductivity κ, the viscosity μ and the density-gradient heat-flux
/// coefficient n μ (dimensionless: m = d = g = 1) of the profile equations dp/dz = -n,
/// dq/dz = -P_c, q = -κ dT/dz - μ dn/dz and p = n T f(n) (Huan et al., Phys. Rev. E 69, 041302
/// (2004), eqs. (5)-(7) and (9); §1 of docs/physics/model.md in the granhydro source repository).
///
/// `Closure(name, **parameters)`, e.g. `Closure("garzo-dufty", restitution=0.87,
/// pair_correlation="carnahan-starling")`; `granhydro.closures()` lists the names, papers and
/// parameters. Immutable and thread-safe; pickles.
#[pyclass(name = "Closure", module = "granhydro", frozen)]
pub struct PyClosure {
    pub inner: Arc<dyn Closure>,
}

impl PyClosure {
    pub fn new(inner: Box<dyn Closure>) -> PyClosure {
        PyClosure {
            inner: inner.into(),
        }
    }

    /// A registered closure by name, with its default parameters.
    pub fn from_name(name: &str) -> PyResult<PyClosure> {
        closure_from_parameters(name, Map::new())
            .map(PyClosure::new)
            .map_err(|e| closure_error(&e))
    }

    /// The closure as its JSON specification (`{"type": name, ...parameters}`).
    pub fn spec(&self) -> String {
        serde_json::to_string(self.inner.as_ref()).unwrap_or_default()
    }

    /// An owned copy of the closure (through its specification).
    pub fn boxed(&self) -> PyResult<Box<dyn Closure>> {
        owned(self.inner.as_ref())
    }
}

/// An owned copy of a closure (through its specification), its failure a Python error: the
/// one place the copies the module hands out are made.
pub fn owned(closure: &dyn Closure) -> PyResult<Box<dyn Closure>> {
    closure.try_clone().map_err(|e| closure_error(&e))
}

/// The six coefficients of a closure at each state, as arrays of the states' shape (units of
/// the dimensionless model, m = d = g = 1 and k_B = 1; `granhydro_closures::Coefficients`).
#[pyclass(name = "Coefficients", module = "granhydro", frozen)]
pub struct Coefficients {
    /// The equation of state f = p/(n T), dimensionless.
    #[pyo3(get)]
    f: Py<PyAny>,
    /// df/dn*, in d³.
    #[pyo3(get)]
    dfdn: Py<PyAny>,
    /// P_c, the collisional energy loss per volume and time, in m g^{3/2} d^{-5/2}.
    #[pyo3(get)]
    pc: Py<PyAny>,
    /// κ, the thermal conductivity (coefficient of -dT/dz in q), in g^{1/2} d^{-3/2}.
    #[pyo3(get)]
    kappa: Py<PyAny>,
    /// μ, the coefficient of -dn/dz in q, in m g^{3/2} d^{5/2}: always a masked array, masked
    /// where it is infinite (n* = 0 for theories with μ ∝ 1/n*; use `n_mu` there).
    #[pyo3(get)]
    mu: Py<PyAny>,
    /// n* μ, in m g^{3/2} d^{-1/2}, finite as n* → 0.
    #[pyo3(get)]
    n_mu: Py<PyAny>,
}

#[pymethods]
impl Coefficients {
    /// The arrays as a dict `{"f": ..., "dfdn": ..., ...}`.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in self.items(py) {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let values: Vec<Py<PyAny>> = self.items(py).into_iter().map(|(_, v)| v).collect();
        PyTuple::new(py, values)?
            .into_any()
            .try_iter()
            .map(Bound::into_any)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let mut parts = Vec::new();
        for (k, v) in self.items(py) {
            parts.push(format!("{k}={}", v.bind(py).repr()?));
        }
        Ok(format!("Coefficients({})", parts.join(", ")))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.import("granhydro")?.getattr("_restore_coefficients")?;
        let values: Vec<Py<PyAny>> = self.items(py).into_iter().map(|(_, v)| v).collect();
        PyTuple::new(
            py,
            [
                restore.unbind(),
                PyTuple::new(py, values)?.into_any().unbind(),
            ],
        )
    }
}

impl Coefficients {
    fn items(&self, py: Python<'_>) -> [(&'static str, Py<PyAny>); 6] {
        [
            ("f", self.f.clone_ref(py)),
            ("dfdn", self.dfdn.clone_ref(py)),
            ("pc", self.pc.clone_ref(py)),
            ("kappa", self.kappa.clone_ref(py)),
            ("mu", self.mu.clone_ref(py)),
            ("n_mu", self.n_mu.clone_ref(py)),
        ]
    }
}

/// Rebuilds coefficients from their six arrays (pickling).
#[pyfunction]
pub fn _coefficients(
    py: Python<'_>,
    f: Py<PyAny>,
    dfdn: Py<PyAny>,
    pc: Py<PyAny>,
    kappa: Py<PyAny>,
    mu: Py<PyAny>,
    n_mu: Py<PyAny>,
) -> PyResult<Coefficients> {
    // read-only again after the round trip, as when they were made
    for a in [&f, &dfdn, &pc, &kappa, &mu, &n_mu] {
        read_only(a.bind(py))?;
    }
    Ok(Coefficients {
        f,
        dfdn,
        pc,
        kappa,
        mu,
        n_mu,
    })
}

/// A closure's refusal of state `i` of an evaluation, naming the state.
fn state_error(n: &[f64], t: &[f64], i: usize, e: &granhydro_closures::ClosureError) -> PyErr {
    closure_error_in(
        &format!(
            "state {i} (n* = {}, T* = {})",
            short_number(n[i]),
            short_number(t[i])
        ),
        e,
    )
}

/// States evaluated between two looks at the stop request (a few milliseconds' work), and the
/// size from which an evaluation runs interruptibly (`crate::interrupt`): below it the call is
/// over before a Ctrl-C could matter, and spawns no thread.
const INTERRUPT_CHUNK: usize = 1 << 16;

/// The states of an evaluation: the densities and temperatures broadcast together (a masked
/// state replaced by n* = 0, T* = 1, which every closure accepts), their shape, and the mask
/// where an input was a masked array.
struct States<'py> {
    n: PyReadonlyArrayDyn<'py, f64>,
    t: PyReadonlyArrayDyn<'py, f64>,
    shape: Bound<'py, PyAny>,
    mask: Option<Bound<'py, PyAny>>,
}

impl<'py> States<'py> {
    fn of(py: Python<'py>, n: &Bound<'py, PyAny>, t: &Bound<'py, PyAny>) -> PyResult<Self> {
        let np = py.import("numpy")?;
        let ma = np.getattr("ma")?;
        let is_masked = |x: &Bound<'py, PyAny>| -> PyResult<bool> {
            ma.call_method1("isMaskedArray", (x,))?.is_truthy()
        };
        let data = |x: &Bound<'py, PyAny>| -> PyResult<Bound<'py, PyAny>> {
            np.call_method1("asarray", (ma.call_method1("getdata", (x,))?, "float64"))
        };
        // a tuple from numpy 2, a list from numpy 1
        let pair: Vec<Bound<'py, PyAny>> = np
            .call_method1("broadcast_arrays", (data(n)?, data(t)?))?
            .extract()?;
        let [mut a, mut b]: [Bound<'py, PyAny>; 2] = pair
            .try_into()
            .map_err(|_| internal("broadcast_arrays gave no pair".into()))?;
        let shape = a.getattr("shape")?;
        let mask = if is_masked(n)? || is_masked(t)? {
            let either = np.call_method1(
                "logical_or",
                (
                    ma.call_method1("getmaskarray", (n,))?,
                    ma.call_method1("getmaskarray", (t,))?,
                ),
            )?;
            let m = np.call_method1("broadcast_to", (either, &shape))?;
            a = np.call_method1("where", (&m, 0.0, a))?;
            b = np.call_method1("where", (&m, 1.0, b))?;
            Some(np.call_method1("array", (m,))?)
        } else {
            None
        };
        Ok(States {
            n: contiguous(py, &a)?,
            t: contiguous(py, &b)?,
            shape,
            mask,
        })
    }

    /// One coefficient as a read-only array of the states' shape, masked where an input was
    /// masked and, with `mask_infinite`, where it is not finite (a masked array then even where
    /// nothing is masked, so that its type does not depend on the values).
    fn output(
        &self,
        py: Python<'py>,
        values: Vec<f64>,
        mask_infinite: bool,
    ) -> PyResult<Py<PyAny>> {
        let np = py.import("numpy")?;
        let data = PyArray1::from_vec(py, values)
            .reshape(self.shape.extract::<Vec<usize>>()?)?
            .into_any();
        read_only(&data)?;
        if self.mask.is_none() && !mask_infinite {
            return Ok(data.unbind());
        }
        let mut mask = match &self.mask {
            Some(m) => m.clone(),
            None => np.call_method1("zeros", (&self.shape, "bool"))?,
        };
        if mask_infinite {
            let infinite =
                np.call_method1("logical_not", (np.call_method1("isfinite", (&data,))?,))?;
            mask = np.call_method1("logical_or", (mask, infinite))?;
        }
        // the mask stays writable: arrays computed from the output (np.ma.exp(c.f)) share it
        let kwargs = PyDict::new(py);
        kwargs.set_item("mask", mask)?;
        Ok(np
            .getattr("ma")?
            .getattr("MaskedArray")?
            .call((data,), Some(&kwargs))?
            .unbind())
    }
}

/// A `GranhydroWarning` when a density lies above the closure's packing density (random close
/// packing, or the pole of its pair correlation below it), where its formulas still give
/// numbers but no fluid theory holds.
fn warn_above_packing(py: Python<'_>, closure: &dyn Closure, n: &[f64]) -> PyResult<()> {
    let limit = closure.packing_density();
    let Some(i) = n.iter().position(|&x| x > limit) else {
        return Ok(());
    };
    let count = n.iter().filter(|&&x| x > limit).count();
    crate::errors::warn(
        py,
        &format!(
            "{count} state(s) above the packing density n* = {} of `{}` (the first: state {i}, \
             n* = {}): the closure's formulas give numbers there but describe no fluid",
            granhydro_text::decimals(limit, 3),
            closure.name(),
            short_number(n[i])
        ),
    )
}

/// Evaluates `closure` at every state (n[i], T[i]) into six vectors, checked: the first state
/// the closure refuses is an error naming its index.
fn evaluate_all(
    closure: &dyn Closure,
    n: &[f64],
    t: &[f64],
    stop: Option<&Stop>,
) -> Result<[Vec<f64>; 6], (usize, granhydro_closures::ClosureError)> {
    let mut out: [Vec<f64>; 6] = std::array::from_fn(|_| Vec::with_capacity(n.len()));
    for (i, (&d, &temp)) in n.iter().zip(t).enumerate() {
        // an interrupted call returns what it has (discarded: the signal is raised instead)
        if i % INTERRUPT_CHUNK == 0 && stop.is_some_and(Stop::requested) {
            break;
        }
        let c = closure
            .coefficients(State::new(d, temp))
            .map_err(|e| (i, e))?;
        for (o, v) in out
            .iter_mut()
            .zip([c.f, c.dfdn, c.pc, c.kappa, c.mu, c.n_mu])
        {
            o.push(v);
        }
    }
    Ok(out)
}

#[pymethods]
impl PyClosure {
    #[new]
    #[pyo3(signature = (name, /, **parameters))]
    fn py_new(name: &str, parameters: Option<&Bound<'_, PyDict>>) -> PyResult<PyClosure> {
        let map = match parameters {
            Some(p) => match to_json(p.as_any(), "closure parameters")? {
                Value::Object(m) => m,
                _ => Map::new(),
            },
            None => Map::new(),
        };
        closure_from_parameters(name, map)
            .map(PyClosure::new)
            .map_err(|e| closure_error(&e))
    }

    /// A closure from its JSON specification (`{"type": "lun", "restitution": 0.9}`).
    #[staticmethod]
    pub fn from_json(text: &str) -> PyResult<PyClosure> {
        closure_from_json(text)
            .map(PyClosure::new)
            .map_err(|e| closure_error(&e))
    }

    /// The registry name.
    #[getter]
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    /// The paper, with journal reference.
    #[getter]
    fn paper(&self) -> &'static str {
        self.inner.paper()
    }

    /// The normal restitution coefficient ε.
    #[getter]
    fn restitution(&self) -> f64 {
        self.inner.restitution()
    }

    /// The pair correlation at contact χ(φ) (dense theories), else None.
    #[getter]
    fn pair_correlation(&self) -> Option<&'static str> {
        self.inner.pair_correlation().map(|m| m.name())
    }

    /// The densest fluid state n* (random close packing, or the pair correlation's pole below
    /// it), in d⁻³; infinite for a dilute theory.
    #[getter]
    fn packing_density(&self) -> f64 {
        self.inner.packing_density()
    }

    /// The parameters as a dict (the keys of a closure file).
    #[getter]
    fn parameters(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_py(py, &Value::Object(self.inner.parameters()))
    }

    /// The range the theory is meant for: `max_solid_fraction`, `min_restitution`, `basis`.
    #[getter]
    fn validity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let v = self.inner.validity();
        let d = PyDict::new(py);
        d.set_item("max_solid_fraction", v.max_solid_fraction)?;
        d.set_item("min_restitution", v.min_restitution)?;
        d.set_item("basis", v.basis)?;
        Ok(d)
    }

    /// The same closure at another ε, every other parameter kept.
    fn with_restitution(&self, restitution: f64) -> PyResult<PyClosure> {
        self.inner
            .with_restitution(restitution)
            .map(PyClosure::new)
            .map_err(|e| closure_error(&e))
    }

    /// The same closure with one parameter changed.
    fn with_parameter(&self, parameter: &str, value: &Bound<'_, PyAny>) -> PyResult<PyClosure> {
        let v = to_json(value, parameter)?;
        self.inner
            .with_parameter(parameter, v)
            .map(PyClosure::new)
            .map_err(|e| closure_error(&e))
    }

    /// The JSON specification, `{"type": name, ...parameters}`.
    fn to_json(&self) -> String {
        self.spec()
    }

    /// The coefficients at densities `n` (n* = n d³ ≥ 0, below the packing density) and
    /// temperatures `T` (T* = T/(m g d) > 0), broadcast together as numpy broadcasts: six
    /// read-only arrays of the broadcast shape (`f`, `dfdn`, `pc`, `kappa`, `mu`, `n_mu`).
    /// `mu` is always a masked array (masked where it is infinite, n* = 0 for the theories
    /// with μ ∝ 1/n*). A masked input's states are evaluated at n* = 0, T* = 1 in their place
    /// (their values never reach the closure) and every output is masked there. A density
    /// above the closure's packing density (random close packing, where no fluid theory holds)
    /// is evaluated with a `GranhydroWarning`. The GIL is released while they are computed, and
    /// Ctrl-C stops a call on 65 536 states or more. A state outside the closure's domain raises `InputError`
    /// naming its index (in the flattened broadcast arrays).
    #[pyo3(name = "evaluate", signature = (n, T))]
    #[allow(non_snake_case)]
    fn evaluate(
        &self,
        py: Python<'_>,
        n: &Bound<'_, PyAny>,
        T: &Bound<'_, PyAny>,
    ) -> PyResult<Coefficients> {
        let states = States::of(py, n, T)?;
        let (ns, ts) = (states.n.as_slice()?, states.t.as_slice()?);
        let closure = self.inner.as_ref();
        let out = if ns.len() < INTERRUPT_CHUNK {
            py.detach(|| guarded(|| evaluate_all(closure, ns, ts, None)))
                .map_err(internal)?
        } else {
            interruptible(py, |stop| evaluate_all(closure, ns, ts, Some(stop)))?
        };
        let out = out.map_err(|(i, e)| state_error(ns, ts, i, &e))?;
        warn_above_packing(py, closure, ns)?;
        let [f, dfdn, pc, kappa, mu, n_mu] = out;
        Ok(Coefficients {
            f: states.output(py, f, false)?,
            dfdn: states.output(py, dfdn, false)?,
            pc: states.output(py, pc, false)?,
            kappa: states.output(py, kappa, false)?,
            mu: states.output(py, mu, true)?,
            n_mu: states.output(py, n_mu, false)?,
        })
    }

    /// The shear viscosity η and the bulk viscosity η_b at densities `n` and temperatures `T`
    /// (broadcast as in `evaluate`), in m (g d)^{1/2}/d², for the time-dependent hydrodynamics
    /// (docs/physics/closures.md §10 in the granhydro source repository): a dict of read-only
    /// arrays `shear`, `bulk`, masked where an input was masked. A theory without them raises
    /// `InputError` of kind `not_supplied` naming those with them.
    #[pyo3(signature = (n, T))]
    #[allow(non_snake_case)]
    fn viscosities<'py>(
        &self,
        py: Python<'py>,
        n: &Bound<'py, PyAny>,
        T: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let states = States::of(py, n, T)?;
        let (ns, ts) = (states.n.as_slice()?, states.t.as_slice()?);
        let closure = self.inner.as_ref();
        let out = py
            .detach(|| {
                guarded(|| {
                    ns.iter()
                        .zip(ts)
                        .enumerate()
                        .map(|(i, (&d, &t))| {
                            closure.viscosities(State::new(d, t)).map_err(|e| (i, e))
                        })
                        .collect::<Result<Vec<_>, _>>()
                })
            })
            .map_err(internal)?
            .map_err(|(i, e)| state_error(ns, ts, i, &e))?;
        let d = PyDict::new(py);
        d.set_item(
            "shear",
            states.output(py, out.iter().map(|v| v.shear).collect(), false)?,
        )?;
        d.set_item(
            "bulk",
            states.output(py, out.iter().map(|v| v.bulk).collect(), false)?,
        )?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("granhydro.Closure.from_json('{}')", self.spec())
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyClosure>()
            .is_ok_and(|o| o.get().spec() == self.spec())
    }

    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.spec().hash(&mut h);
        h.finish()
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(py, "closure", self.spec())
    }
}

/// Benchmark hook (`bench/bench.py`): the seconds the Rust core takes for the loop of
/// `Closure.evaluate` over two equal-length float64 arrays, without the conversions around
/// it, so that the Python call can be set beside it.
#[pyfunction]
#[pyo3(signature = (closure, n, T))]
#[allow(non_snake_case)]
pub fn _evaluate_seconds(
    py: Python<'_>,
    closure: &PyClosure,
    n: numpy::PyReadonlyArray1<'_, f64>,
    T: numpy::PyReadonlyArray1<'_, f64>,
) -> PyResult<f64> {
    let (ns, ts) = (n.as_slice()?, T.as_slice()?);
    let c = closure.inner.as_ref();
    let (result, seconds) = py.detach(|| {
        let start = std::time::Instant::now();
        let r = evaluate_all(c, ns, ts, None);
        (r, start.elapsed().as_secs_f64())
    });
    result.map_err(|(i, e)| closure_error_in(&format!("state {i}"), &e))?;
    Ok(seconds)
}

/// `(granhydro._restore, (kind, state))`: how every granhydro object pickles (its state is its
/// JSON form, rebuilt and checked by the library on unpickling).
pub fn reduce<'py>(py: Python<'py>, kind: &str, state: String) -> PyResult<Bound<'py, PyTuple>> {
    let restore = py.import("granhydro")?.getattr("_restore")?;
    let args = PyTuple::new(py, [kind.to_owned(), state])?;
    PyTuple::new(py, [restore.unbind(), args.into_any().unbind()])
}

/// The registered closures: one dict each with `name`, `paper`, `dense` (takes a
/// `pair_correlation`), `parameters` (those with a default, at their default), `required` (the
/// parameters a specification must give: they have none) and `validity` (of the example
/// instance).
#[pyfunction]
pub fn closures(py: Python<'_>) -> PyResult<Vec<Py<PyAny>>> {
    registered()
        .into_iter()
        .map(|info| {
            let d = PyDict::new(py);
            d.set_item("name", info.name)?;
            d.set_item("paper", info.paper)?;
            d.set_item("dense", info.dense)?;
            let mut defaults = info.parameters.clone();
            defaults.retain(|key, _| !info.required.contains(key));
            d.set_item("parameters", to_py(py, &Value::Object(defaults))?)?;
            d.set_item("required", info.required.clone())?;
            let closure = closure_from_parameters(info.name, info.parameters)
                .map_err(|e| closure_error(&e))?;
            d.set_item("validity", PyClosure::new(closure).validity(py)?)?;
            Ok(d.into_any().unbind())
        })
        .collect()
}
