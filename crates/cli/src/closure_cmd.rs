//! `granhydro closure list | eval`.

use crate::CliError;
use clap::{Args, Subcommand, ValueEnum};
use granhydro_closures::{
    Closure, PairCorrelation, State, closure_by_name, closure_from_toml, registered,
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

/// A closure given by name and parameters, or by a TOML file.
#[derive(Args, Debug, Clone)]
pub struct ClosureSpec {
    /// Closure name (see `granhydro closure list`).
    #[arg(long, conflicts_with = "closure_file")]
    pub closure: Option<String>,
    /// Normal restitution coefficient ε ∈ (0, 1].
    #[arg(long, allow_negative_numbers = true)]
    pub restitution: Option<f64>,
    /// Pair correlation at contact for dense closures: carnahan-starling (default), ma-ahmadi,
    /// torquato, lun-savage.
    #[arg(long)]
    pub pair_correlation: Option<String>,
    /// A TOML file with the closure, e.g. `type = "garzo-dufty"`, `restitution = 0.87`.
    #[arg(long, value_name = "SPEC.toml")]
    pub closure_file: Option<PathBuf>,
}

impl ClosureSpec {
    /// Builds the closure the flags describe.
    pub fn build(&self) -> Result<Box<dyn Closure>, CliError> {
        if let Some(path) = &self.closure_file {
            if self.restitution.is_some() || self.pair_correlation.is_some() {
                return Err(CliError::Input(
                    "--closure-file carries its own parameters; drop --restitution and --pair-correlation".into(),
                ));
            }
            let text = std::fs::read_to_string(path).map_err(|e| {
                CliError::Input(format!("cannot read closure file {}: {e}", path.display()))
            })?;
            return closure_from_toml(&text)
                .map_err(|e| CliError::Input(format!("{}: {e}", path.display())));
        }
        let name = self.closure.as_deref().ok_or_else(|| {
            CliError::Input(
                "give --closure NAME (see `granhydro closure list`) or --closure-file SPEC.toml"
                    .into(),
            )
        })?;
        let model = self
            .pair_correlation
            .as_deref()
            .map(str::parse::<PairCorrelation>)
            .transpose()
            .map_err(|e| CliError::Input(e.to_string()))?;
        Ok(closure_by_name(name, self.restitution, model)?)
    }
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
                println!(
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
            println!("{obj}");
        }
        Format::Text => {
            let pc = closure
                .pair_correlation()
                .map(|m| format!(", chi = {m}"))
                .unwrap_or_default();
            println!(
                "{} (restitution {}{pc}) at n* = {}, T* = {} (dimensionless, m = d = g = 1)",
                closure.name(),
                closure.restitution(),
                args.density,
                args.temperature
            );
            println!("  f      = p/(nT)                 {:>24.16e}", c.f);
            println!("  df/dn*                          {:>24.16e}", c.dfdn);
            println!("  P_c    collisional loss         {:>24.16e}", c.pc);
            println!("  kappa  heat conductivity        {:>24.16e}", c.kappa);
            println!("  mu     density-gradient coeff.  {:>24.16e}", c.mu);
        }
    }
    Ok(())
}
