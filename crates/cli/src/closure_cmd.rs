//! `granhydro closure list | eval`.

use crate::CliError;
use crate::spec_file;
use clap::{Args, Subcommand, ValueEnum};
use granhydro_closures::{
    Closure, PairCorrelation, State, closure_by_name, closure_from_json, closure_from_toml,
    closure_like, registered,
};
use std::path::PathBuf;

#[derive(Subcommand, Debug)]
pub enum ClosureCommand {
    /// The registered closures, one per line: name, paper, parameters with their defaults.
    List,
    /// Evaluate f, df/dn*, P_c, κ and μ of a closure at one state (n*, T*).
    Eval(EvalArgs),
}

/// Output format.
#[derive(Clone, Copy, Debug, Default, ValueEnum, PartialEq, Eq)]
pub enum Format {
    /// Human-readable text.
    #[default]
    Text,
    /// One JSON object.
    Json,
}

/// A closure given by name and parameters, or by a TOML or JSON file; over a scene's closure,
/// each flag changes what it names and keeps the rest.
#[derive(Args, Debug, Clone)]
pub struct ClosureSpec {
    /// Closure name (see `granhydro closure list`). Over a scene or example: that theory with
    /// the scene's restitution and pair correlation.
    #[arg(long, conflicts_with = "closure_file")]
    pub closure: Option<String>,
    /// Normal restitution coefficient ε ∈ (0, 1]; over a scene, example or closure file it
    /// replaces theirs.
    #[arg(long, allow_negative_numbers = true)]
    pub restitution: Option<f64>,
    /// Pair correlation at contact for dense closures: carnahan-starling (default), ma-ahmadi,
    /// torquato, lun-savage; over a scene, example or closure file it replaces theirs.
    #[arg(long)]
    pub pair_correlation: Option<String>,
    /// A closure file: TOML (`type = "garzo-dufty"` and `restitution = 0.87` on their own
    /// lines, or as in a scene file `closure = { type = "garzo-dufty", restitution = 0.87 }`),
    /// or the same in JSON for a name ending in `.json`.
    #[arg(long, value_name = "SPEC.toml")]
    pub closure_file: Option<PathBuf>,
}

impl ClosureSpec {
    /// Whether the flags name a closure (by name or file), not only some of its parameters.
    pub fn names_a_closure(&self) -> bool {
        self.closure.is_some() || self.closure_file.is_some()
    }

    /// Whether any closure flag is given.
    pub fn is_given(&self) -> bool {
        self.names_a_closure() || self.restitution.is_some() || self.pair_correlation.is_some()
    }

    /// Builds the closure the flags describe.
    pub fn build(&self) -> Result<Box<dyn Closure>, CliError> {
        self.build_over(None)
    }

    /// The closure the flags describe over `base` (a scene's closure), the flags winning:
    /// `--closure-file` or `--closure NAME` replace the theory (NAME with the restitution and
    /// pair correlation of `base`), then `--restitution` and `--pair-correlation` set theirs.
    pub fn build_over(&self, base: Option<&dyn Closure>) -> Result<Box<dyn Closure>, CliError> {
        let model = self
            .pair_correlation
            .as_deref()
            .map(str::parse::<PairCorrelation>)
            .transpose()
            .map_err(|e| CliError::Input(e.to_string()))?;
        let mut closure = match (&self.closure_file, self.closure.as_deref(), base) {
            (Some(path), _, _) => {
                spec_file::read(path, "closure file", closure_from_toml, closure_from_json)?
            }
            (None, Some(name), Some(base)) => closure_like(name, base)?,
            (None, Some(name), None) => {
                return Ok(closure_by_name(name, self.restitution, model)?);
            }
            (None, None, Some(base)) => base.try_clone()?,
            (None, None, None) => {
                return Err(CliError::Input(
                    "give --closure NAME (see `granhydro closure list`) or --closure-file \
                     SPEC.toml"
                        .into(),
                ));
            }
        };
        if let Some(e) = self.restitution {
            closure = closure.with_restitution(e)?;
        }
        if let Some(m) = model {
            closure = closure.with_parameter("pair_correlation", m.name())?;
        }
        Ok(closure)
    }
}

/// Checks that a `--closures` list names each closure once (by the registered names the
/// closures were built with): a closure given twice would be solved or fitted twice.
pub fn check_distinct_closures<'a>(
    names: impl IntoIterator<Item = &'a str>,
) -> Result<(), CliError> {
    let mut seen: Vec<&str> = Vec::new();
    for name in names {
        if seen.contains(&name) {
            return Err(CliError::Input(format!(
                "--closures names `{name}` twice: give each closure once"
            )));
        }
        seen.push(name);
    }
    Ok(())
}

#[derive(Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    pub spec: ClosureSpec,
    /// Reduced density n* = n d³ (≥ 0, below the packing pole).
    #[arg(long, allow_negative_numbers = true)]
    pub density: f64,
    /// Reduced granular temperature T* = T/(m g d) (> 0).
    #[arg(long, allow_negative_numbers = true)]
    pub temperature: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t)]
    pub format: Format,
}

pub fn run(cmd: ClosureCommand) -> Result<(), CliError> {
    match cmd {
        ClosureCommand::List => {
            // Every closure registered in this binary, with its parameters: required ones by
            // name, the others with their defaults.
            for info in registered() {
                let parameters: Vec<String> = info
                    .parameters
                    .iter()
                    .map(|(k, v)| {
                        if info.required.contains(k) {
                            format!("{k} (required)")
                        } else {
                            format!("{k} = {v}")
                        }
                    })
                    .collect();
                out!(
                    "{:<22} {}  [{}]",
                    info.name,
                    info.paper,
                    parameters.join(", ")
                );
            }
            Ok(())
        }
        ClosureCommand::Eval(args) => eval(args),
    }
}

fn eval(args: EvalArgs) -> Result<(), CliError> {
    let closure = args.spec.build()?;
    let c = closure.coefficients(State::new(args.density, args.temperature))?;
    if !c.mu.is_finite() {
        return Err(CliError::Input(format!(
            "mu of `{}` is infinite at n* = 0 (only n*·mu = {} is finite); give --density > 0",
            closure.name(),
            c.n_mu
        )));
    }
    match args.format {
        Format::Json => {
            let obj = serde_json::json!({
                "f": c.f, "dfdn": c.dfdn, "pc": c.pc, "kappa": c.kappa, "mu": c.mu,
            });
            out!("{obj}");
        }
        Format::Text => {
            out!(
                "{} at n* = {}, T* = {} (dimensionless, m = d = g = 1)",
                granhydro_closures::describe(closure.as_ref()),
                granhydro_text::short_number(args.density),
                granhydro_text::short_number(args.temperature)
            );
            out!("  f      = p/(nT)                 {:>24.16e}", c.f);
            out!("  df/dn*                          {:>24.16e}", c.dfdn);
            out!("  P_c    collisional loss         {:>24.16e}", c.pc);
            out!("  kappa  heat conductivity        {:>24.16e}", c.kappa);
            out!("  mu     density-gradient coeff.  {:>24.16e}", c.mu);
        }
    }
    Ok(())
}
