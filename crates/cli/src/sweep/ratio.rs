//! Our time against the peers' at equal or better accuracy, from the rows of one sweep.
//!
//! The rule: for an accuracy level k, a method's time is the least median time over the rtol
//! grid among its successful runs with mescd ≥ k; ours is the least of our methods' times,
//! the best peer's the least of the peers'; the ratio is ours / the best peer's (below 1: ours
//! is faster). The levels are k = 5 … 9, the digits that the accuracy bar mescd ≥
//! −log10(rtol) − 1 asks at rtol 1e-6 … 1e-10.

use super::{METHODS, Method, Origin, Row};
use crate::CliError;

/// The accuracy levels k (mescd ≥ k) of the ratio.
pub const LEVELS: [f64; 5] = [5.0, 6.0, 7.0, 8.0, 9.0];

/// A method's fastest run reaching a level.
#[derive(Clone, Copy)]
pub struct Fastest {
    /// The method.
    pub method: &'static Method,
    /// The rtol of the run.
    pub rtol: f64,
    /// Its median wall time, seconds.
    pub seconds: f64,
}

/// The fastest successful run with mescd ≥ `level` among the rows of the methods `keep` selects.
pub fn fastest(rows: &[Row], level: f64, keep: impl Fn(&Method) -> bool) -> Option<Fastest> {
    rows.iter()
        .filter(|r| keep(r.method))
        .filter_map(|r| {
            let w = r.result.as_ref().ok()?;
            (w.mescd >= level).then_some(Fastest {
                method: r.method,
                rtol: r.tol.rtol,
                seconds: w.median_seconds,
            })
        })
        .min_by(|a, b| a.seconds.total_cmp(&b.seconds))
}

/// A time in µs, or "—" for none.
fn micros(f: Option<Fastest>) -> String {
    f.map_or_else(|| "—".to_owned(), |f| format!("{:.1}", f.seconds * 1e6))
}

/// The ratio table of the text output: per level, our fastest time (method and rtol), each
/// peer's, and ours / the best peer's.
pub fn print(rows: &[Row]) -> Result<(), CliError> {
    let peers: Vec<&Method> = METHODS
        .iter()
        .filter(|m| m.origin == Origin::Peer)
        .collect();
    out!();
    if peers.is_empty() {
        out!("time ratio against the peers: no peer in this build (cargo feature `peer`)");
        return Ok(());
    }
    out!(
        "time at equal or better accuracy: per level k, each method's least median time over \
         the rtol grid among its runs with mescd >= k (µs; ours: the fastest of our methods); \
         ratio = ours / the best peer's"
    );
    let mut head = format!("{:>3} {:>10} {:<24}", "k", "ours", "(method, rtol)");
    for p in &peers {
        head += &format!(" {:>16}", p.name);
    }
    out!("{head}  {:>6}", "ratio");
    for level in LEVELS {
        let ours = fastest(rows, level, |m| m.origin == Origin::Ours);
        let which = ours.map_or_else(String::new, |f| {
            format!("({}, {:.2e})", f.method.name, f.rtol)
        });
        let mut line = format!("{level:>3} {:>10} {which:<24}", micros(ours));
        for p in &peers {
            line += &format!(
                " {:>16}",
                micros(fastest(rows, level, |m| m.name == p.name))
            );
        }
        let best_peer = fastest(rows, level, |m| m.origin == Origin::Peer);
        let ratio = match (ours, best_peer) {
            (Some(o), Some(p)) => format!("{:.2}", o.seconds / p.seconds),
            _ => "—".to_owned(),
        };
        out!("{line}  {ratio:>6}");
    }
    Ok(())
}
