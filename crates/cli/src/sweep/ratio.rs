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
            (Some(o), Some(p)) if (o.seconds / p.seconds).is_finite() => {
                format!("{:.2}", o.seconds / p.seconds)
            }
            _ => "—".to_owned(),
        };
        out!("{line}  {ratio:>6}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::{Run, Tolerances, Work};
    use super::*;

    static OURS: Method = Method {
        name: "ours",
        origin: Origin::Ours,
        run: |_, _| Err("not run".into()),
    };
    static PEER: Method = Method {
        name: "peer",
        origin: Origin::Peer,
        run: |_, _| Err("not run".into()),
    };

    fn row(method: &'static Method, rtol: f64, outcome: Option<(f64, f64)>) -> Row {
        let run = Run {
            y: vec![],
            rhs_evals: 0,
            jacobian_evals: 0,
            lu_decompositions: 0,
            steps_accepted: 0,
            steps_rejected: 0,
        };
        Row {
            method,
            tol: Tolerances { rtol, atol: rtol },
            result: outcome
                .map(|(mescd, median_seconds)| Work {
                    scd: mescd,
                    mescd,
                    run,
                    median_seconds,
                })
                .ok_or_else(|| "failed".to_owned()),
        }
    }

    /// The least time among the runs reaching the level, whatever their rtol; failed and less
    /// accurate runs do not count, and a level nobody reaches has no time.
    #[test]
    fn fastest_is_the_least_time_among_runs_reaching_the_level() {
        let rows = [
            row(&OURS, 1e-4, Some((5.5, 1e-4))),
            row(&OURS, 1e-6, Some((7.2, 3e-4))),
            row(&OURS, 1e-7, Some((6.9, 2e-4))), // less accurate at a tighter rtol, faster
            row(&PEER, 1e-4, Some((4.9, 1e-5))), // fast, short of 5 digits
            row(&PEER, 1e-6, None),              // failed
            row(&PEER, 1e-8, Some((7.5, 6e-4))),
        ];
        let ours = |m: &Method| m.origin == Origin::Ours;
        let peers = |m: &Method| m.origin == Origin::Peer;
        let at = |level, keep: &dyn Fn(&Method) -> bool| {
            fastest(&rows, level, keep).map(|f| (f.rtol, f.seconds))
        };
        assert_eq!(at(5.0, &ours), Some((1e-4, 1e-4)));
        assert_eq!(at(6.0, &ours), Some((1e-7, 2e-4)));
        assert_eq!(at(7.0, &ours), Some((1e-6, 3e-4)));
        assert_eq!(at(8.0, &ours), None);
        assert_eq!(at(5.0, &peers), Some((1e-8, 6e-4)));
        assert_eq!(at(4.0, &peers), Some((1e-4, 1e-5)));
    }
}
