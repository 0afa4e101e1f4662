//! The NIST StRD nonlinear regression problems (data/reference/nist): certified parameters,
//! standard deviations and residual sums of squares from both starts, side by side with the
//! `levenberg-marquardt` crate. Jacobians are exact, by forward-mode dual numbers.
//!
//! Run with the table: `cargo test --release -p granhydro-lsq --test nist -- --nocapture`.

use granhydro_lsq::dd::Dd;
use granhydro_lsq::{FitOptions, Model, ModelError, Parameter, fit};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A forward-mode dual number v + d ε.
#[derive(Clone, Copy, Debug)]
struct D {
    v: f64,
    d: f64,
}

fn c(v: f64) -> D {
    D { v, d: 0.0 }
}

impl Add for D {
    type Output = D;
    fn add(self, o: D) -> D {
        D {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}
impl Sub for D {
    type Output = D;
    fn sub(self, o: D) -> D {
        D {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}
impl Mul for D {
    type Output = D;
    fn mul(self, o: D) -> D {
        D {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
}
impl Div for D {
    type Output = D;
    fn div(self, o: D) -> D {
        D {
            v: self.v / o.v,
            d: (self.d * o.v - self.v * o.d) / (o.v * o.v),
        }
    }
}
impl Neg for D {
    type Output = D;
    fn neg(self) -> D {
        D {
            v: -self.v,
            d: -self.d,
        }
    }
}
impl D {
    fn exp(self) -> D {
        let e = self.v.exp();
        D {
            v: e,
            d: self.d * e,
        }
    }
    fn sin(self) -> D {
        D {
            v: self.v.sin(),
            d: self.d * self.v.cos(),
        }
    }
    fn cos(self) -> D {
        D {
            v: self.v.cos(),
            d: -self.d * self.v.sin(),
        }
    }
    fn atan(self) -> D {
        D {
            v: self.v.atan(),
            d: self.d / (1.0 + self.v * self.v),
        }
    }
    fn powi(self, n: i32) -> D {
        D {
            v: self.v.powi(n),
            d: self.d * n as f64 * self.v.powi(n - 1),
        }
    }
}

type ModelFn = fn(&[D], &[f64]) -> D;
type ModelDd = fn(&[Dd], &[Dd]) -> Dd;

/// Double-double forms of the models whose residuals lie far below the rounding of their data.
fn model_dd_of(name: &str) -> Option<ModelDd> {
    match name {
        "Lanczos1" | "Lanczos3" => Some(|b, x| {
            b[0] * (-(b[1] * x[0])).exp()
                + b[2] * (-(b[3] * x[0])).exp()
                + b[4] * (-(b[5] * x[0])).exp()
        }),
        _ => None,
    }
}

/// The model of each dataset, as printed in its file.
fn model_of(name: &str) -> ModelFn {
    match name {
        "Misra1a" | "BoxBOD" => |b, x| b[0] * (c(1.0) - (-(b[1] * c(x[0]))).exp()),
        "Chwirut2" => |b, x| (-(b[0] * c(x[0]))).exp() / (b[1] + b[2] * c(x[0])),
        "DanWood" => |b, x| b[0] * (b[1] * c(x[0].ln())).exp(),
        "ENSO" => |b, x| {
            let t = c(2.0 * PI * x[0]);
            b[0] + b[1] * (t / c(12.0)).cos()
                + b[2] * (t / c(12.0)).sin()
                + b[4] * (t / b[3]).cos()
                + b[5] * (t / b[3]).sin()
                + b[7] * (t / b[6]).cos()
                + b[8] * (t / b[6]).sin()
        },
        "Gauss1" | "Gauss3" => |b, x| {
            let xx = c(x[0]);
            b[0] * (-(b[1] * xx)).exp()
                + b[2] * (-((xx - b[3]).powi(2)) / b[4].powi(2)).exp()
                + b[5] * (-((xx - b[6]).powi(2)) / b[7].powi(2)).exp()
        },
        "Hahn1" | "Thurber" => |b, x| {
            let xx = c(x[0]);
            (b[0] + b[1] * xx + b[2] * xx.powi(2) + b[3] * xx.powi(3))
                / (c(1.0) + b[4] * xx + b[5] * xx.powi(2) + b[6] * xx.powi(3))
        },
        "Kirby2" => |b, x| {
            let xx = c(x[0]);
            (b[0] + b[1] * xx + b[2] * xx.powi(2)) / (c(1.0) + b[3] * xx + b[4] * xx.powi(2))
        },
        "Lanczos1" | "Lanczos3" => |b, x| {
            let xx = c(x[0]);
            b[0] * (-(b[1] * xx)).exp() + b[2] * (-(b[3] * xx)).exp() + b[4] * (-(b[5] * xx)).exp()
        },
        "MGH09" => |b, x| {
            let xx = c(x[0]);
            b[0] * (xx * xx + xx * b[1]) / (xx * xx + xx * b[2] + b[3])
        },
        "MGH10" => |b, x| b[0] * (b[1] / (c(x[0]) + b[2])).exp(),
        "MGH17" => {
            |b, x| b[0] + b[1] * (-(c(x[0]) * b[3])).exp() + b[2] * (-(c(x[0]) * b[4])).exp()
        }
        "Misra1d" => |b, x| b[0] * b[1] * c(x[0]) / (c(1.0) + b[1] * c(x[0])),
        "Nelson" => |b, x| b[0] - b[1] * c(x[0]) * (-(b[2] * c(x[1]))).exp(),
        "Rat42" => |b, x| b[0] / (c(1.0) + (b[1] - b[2] * c(x[0])).exp()),
        "Roszman1" => |b, x| b[0] - b[1] * c(x[0]) - (b[2] / (c(x[0]) - b[3])).atan() / c(PI),
        other => panic!("no model for {other}"),
    }
}

struct Dataset {
    y_dd: Vec<Dd>,
    x_dd: Vec<Vec<Dd>>,
    starts: [Vec<f64>; 2],
    certified: Vec<f64>,
    sd: Vec<f64>,
    rss: f64,
    y: Vec<f64>,
    x: Vec<Vec<f64>>,
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

fn load(name: &str) -> Dataset {
    let path = format!(
        "{}/../../data/reference/nist/{name}.dat",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let (mut s1, mut s2, mut cert, mut sd) = (vec![], vec![], vec![], vec![]);
    let mut rss = f64::NAN;
    let mut data_start = None;
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim();
        if t.starts_with('b') && t.contains('=') && cert.len() < 9 && data_start.is_none() {
            let f: Vec<&str> = t.split('=').nth(1).unwrap().split_whitespace().collect();
            if f.len() == 4 {
                s1.push(num(f[0]));
                s2.push(num(f[1]));
                cert.push(num(f[2]));
                sd.push(num(f[3]));
            }
        }
        if t.starts_with("Residual Sum of Squares:") {
            rss = num(t.split(':').nth(1).unwrap().trim());
        }
        if t.starts_with("Data:")
            && (t.contains(" y ") || t.ends_with('x') || t.contains("x2"))
            && !t.contains("Response")
        {
            data_start = Some(i + 1);
        }
    }
    let (mut y, mut x) = (vec![], vec![]);
    let (mut y_dd, mut x_dd) = (vec![], vec![]);
    for l in &lines[data_start.unwrap()..] {
        let f: Vec<f64> = l.split_whitespace().map(num).collect();
        if f.is_empty() {
            continue;
        }
        let fd: Vec<Dd> = l
            .split_whitespace()
            .map(|c| Dd::parse(c).unwrap())
            .collect();
        y_dd.push(fd[0]);
        x_dd.push(fd[1..].to_vec());
        y.push(if name == "Nelson" { f[0].ln() } else { f[0] });
        x.push(f[1..].to_vec());
    }
    Dataset {
        y_dd,
        x_dd,
        starts: [s1, s2],
        certified: cert,
        sd,
        rss,
        y,
        x,
    }
}

struct Nist<'a> {
    f: ModelFn,
    f_dd: Option<ModelDd>,
    data: &'a Dataset,
}

impl Model for Nist<'_> {
    fn residual_count(&self) -> usize {
        self.data.y.len()
    }
    fn residuals(&self, b: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        let bd: Vec<D> = b.iter().map(|&v| c(v)).collect();
        for (i, (y, x)) in self.data.y.iter().zip(&self.data.x).enumerate() {
            out[i] = (self.f)(&bd, x).v - y;
        }
        Ok(())
    }
    fn residuals_dd(&self, b: &[Dd], out: &mut [Dd]) -> Option<Result<(), ModelError>> {
        let f = self.f_dd?;
        for (i, (y, x)) in self.data.y_dd.iter().zip(&self.data.x_dd).enumerate() {
            out[i] = f(b, x) - *y;
        }
        Some(Ok(()))
    }
    fn jacobian(&self, b: &[f64], out: &mut DMatrix<f64>) -> Option<Result<(), ModelError>> {
        for k in 0..b.len() {
            let bd: Vec<D> = b
                .iter()
                .enumerate()
                .map(|(i, &v)| D {
                    v,
                    d: if i == k { 1.0 } else { 0.0 },
                })
                .collect();
            for (i, x) in self.data.x.iter().enumerate() {
                out[(i, k)] = (self.f)(&bd, x).d;
            }
        }
        Some(Ok(()))
    }
}

/// The same problem for the levenberg-marquardt crate.
struct Peer<'a> {
    model: Nist<'a>,
    b: DVector<f64>,
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Peer<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;
    fn set_params(&mut self, x: &DVector<f64>) {
        self.b.copy_from(x);
    }
    fn params(&self) -> DVector<f64> {
        self.b.clone()
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        let mut r = vec![0.0; self.model.residual_count()];
        self.model.residuals(self.b.as_slice(), &mut r).ok()?;
        r.iter()
            .all(|v| v.is_finite())
            .then(|| DVector::from_vec(r))
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let mut j = DMatrix::zeros(self.model.residual_count(), self.b.len());
        self.model.jacobian(self.b.as_slice(), &mut j)?.ok()?;
        j.iter().all(|v| v.is_finite()).then_some(j)
    }
}

/// Log relative error: the number of correct significant digits (capped at 15).
fn lre(est: f64, cert: f64) -> f64 {
    if est == cert {
        return 15.0;
    }
    let rel = ((est - cert) / cert).abs();
    if rel.is_nan() {
        0.0
    } else {
        (-rel.log10()).clamp(0.0, 15.0)
    }
}

const NAMES: [&str; 19] = [
    "Misra1a", "Chwirut2", "DanWood", "Misra1d", "Gauss1", "Gauss3", "Lanczos3", "Lanczos1",
    "Kirby2", "Hahn1", "Nelson", "MGH17", "ENSO", "Roszman1", "BoxBOD", "Rat42", "MGH09", "MGH10",
    "Thurber",
];

#[test]
fn nist_strd_certified_values() {
    let options = FitOptions {
        ftol: 1e-15,
        xtol: 1e-15,
        gtol: 0.0,
        max_iterations: 10_000,
        max_evaluations: 20_000,
        absolute_sigma: false,
    };
    println!(
        "{:<9} {:>5} | {:>6} {:>6} {:>6} {:>5} {:>5} {:<14} | {:>6} {:>6} {:>5}",
        "dataset", "start", "b", "sd", "RSS", "f", "J", "termination", "peer b", "RSS", "f"
    );
    let mut failures = Vec::new();
    let mut start1_misses = Vec::new();
    for name in NAMES {
        let data = load(name);
        assert_eq!(data.certified.len(), data.sd.len());
        for (s, start) in data.starts.iter().enumerate() {
            let model = Nist {
                f: model_of(name),
                f_dd: model_dd_of(name),
                data: &data,
            };
            let params: Vec<Parameter> = start
                .iter()
                .enumerate()
                .map(|(i, &v)| Parameter::new(format!("b{}", i + 1), v))
                .collect();
            let ours = fit(&model, &params, &options);
            if let Ok(r) = &ours {
                assert_eq!(
                    r.polished,
                    model_dd_of(name).is_some() && r.converged,
                    "{name}"
                );
            }
            let (digits_b, digits_sd, digits_rss, f, j, term) = match &ours {
                Ok(r) => {
                    let db = r
                        .parameters
                        .iter()
                        .zip(&data.certified)
                        .map(|(p, c)| lre(p.value, *c))
                        .fold(15.0, f64::min);
                    let dsd = r
                        .parameters
                        .iter()
                        .zip(&data.sd)
                        .map(|(p, c)| lre(p.stderr.unwrap_or(f64::NAN), *c))
                        .fold(15.0, f64::min);
                    (
                        db,
                        dsd,
                        lre(r.chi2, data.rss),
                        r.stats.residual_evals,
                        r.stats.jacobian_evals,
                        format!("{:?}", r.termination),
                    )
                }
                Err(e) => (0.0, 0.0, 0.0, 0, 0, format!("error: {e}")),
            };
            // The levenberg-marquardt crate from the same start.
            let peer = Peer {
                model: Nist {
                    f: model_of(name),
                    f_dd: None,
                    data: &data,
                },
                b: DVector::from_vec(start.clone()),
            };
            let (peer, report) = LevenbergMarquardt::new()
                .with_ftol(1e-15)
                .with_xtol(1e-15)
                .with_gtol(0.0)
                .with_patience(1000)
                .minimize(peer);
            let peer_b = peer
                .b
                .iter()
                .zip(&data.certified)
                .map(|(p, c)| lre(*p, *c))
                .fold(15.0, f64::min);
            let peer_rss = lre(2.0 * report.objective_function, data.rss);
            println!(
                "{:<9} {:>5} | {:>6.1} {:>6.1} {:>6.1} {:>5} {:>5} {:<14} | {:>6.1} {:>6.1} {:>5}",
                name,
                s + 1,
                digits_b,
                digits_sd,
                digits_rss,
                f,
                j,
                term,
                peer_b,
                peer_rss,
                report.number_of_evaluations
            );
            // Lanczos1 (RSS 1.4e-25, residuals ~1e-13 on data of order 1) is beyond f64: its
            // residual evaluation alone would leave ~2.7 digits of RSS (the peer's column). Its
            // model supplies double-double residuals on the exact decimal data, and the fit ends
            // with Gauss–Newton steps on double-double parameters (`FitResult::polished`).
            let (need_rss, need_sd) = (8.0, 6.0);
            let reached = digits_rss >= 4.0 || digits_b >= 4.0;
            let ok = digits_b >= 6.0 && digits_sd >= need_sd && digits_rss >= need_rss;
            if s == 1 && !ok {
                failures.push(format!(
                    "{name} start 2: b {digits_b:.1}, sd {digits_sd:.1}, RSS {digits_rss:.1}"
                ));
            }
            if s == 0 {
                if reached && !ok {
                    failures.push(format!(
                        "{name} start 1: b {digits_b:.1}, sd {digits_sd:.1}, RSS {digits_rss:.1}"
                    ));
                }
                if !reached {
                    start1_misses.push(name);
                }
            }
        }
    }
    println!("start 1 runs that did not reach the certified minimum: {start1_misses:?}");
    assert!(failures.is_empty(), "{failures:#?}");
}
