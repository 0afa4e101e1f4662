//! A closure defined outside `crates/closures` plugs in by name exactly like the built-ins:
//! implement `Closure` with `#[typetag::serde(name = ...)]` and it (de)serializes from TOML and
//! JSON, is found by `closure_by_name`, and is checked by the same `coefficients` entry point.

use granhydro_closures::{
    Closure, Coefficients, Restitution, State, closure_by_name, closure_from_toml, haff_loss,
    kappa0,
};
use serde::{Deserialize, Serialize};

/// A toy dilute theory: elastic transport, Haff loss with a tunable prefactor, constant μ*.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ToyDilute {
    restitution: Restitution,
    loss_factor: f64,
}

#[typetag::serde(name = "toy-dilute")]
impl Closure for ToyDilute {
    fn name(&self) -> &'static str {
        "toy-dilute"
    }
    fn restitution(&self) -> f64 {
        self.restitution.get()
    }
    fn evaluate(&self, s: State) -> Coefficients {
        let k0 = kappa0(s.temperature);
        let n_mu = 0.1 * k0 * s.temperature;
        Coefficients {
            f: 1.0,
            dfdn: 0.0,
            pc: self.loss_factor * haff_loss(self.restitution(), 1.0, s.density, s.temperature),
            kappa: k0,
            mu: n_mu / s.density,
            n_mu,
        }
    }
}

#[test]
fn external_closure_plugs_in_by_name() {
    let c =
        closure_from_toml("type = \"toy-dilute\"\nrestitution = 0.8\nloss_factor = 2.0").unwrap();
    assert_eq!(c.name(), "toy-dilute");
    let v = c.coefficients(State::new(0.1, 1.0)).unwrap();
    let reference = 2.0 * haff_loss(0.8, 1.0, 0.1, 1.0);
    assert_eq!(v.pc, reference);
    // the default derivatives (central differences) work for it too
    let d = c.derivatives(State::new(0.1, 1.0));
    assert!((d.d_temperature.pc - 1.5 * v.pc).abs() < 1e-7 * v.pc);
    // JSON round trip through the trait object
    let json = serde_json::to_string(&c).unwrap();
    assert!(json.contains("\"type\":\"toy-dilute\""), "{json}");
    let back: Box<dyn Closure> = serde_json::from_str(&json).unwrap();
    assert_eq!(
        back.evaluate(State::new(0.3, 2.0)),
        c.evaluate(State::new(0.3, 2.0))
    );
    // the registry lists it among the valid names, and validates its restitution
    let msg = closure_by_name("no-such-theory", Some(0.9), None)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("toy-dilute") && msg.contains("garzo-dufty"),
        "{msg}"
    );
    let msg = closure_from_toml("type = \"toy-dilute\"\nrestitution = 0\nloss_factor = 1")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("(0, 1]"), "{msg}");
}
