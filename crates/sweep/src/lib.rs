//! # granhydro-sweep
//!
//! Parameter studies of vibrofluidized granular beds: a sweep file names a base scene, the
//! closures to compare and axes over any scene parameter (restitution, area density or layers
//! at rest, heat input, temperature, pair correlation, tolerance), as lists or linear or log
//! ranges, combined on a full grid or in a Latin-hypercube sample ([`Sweep`]). Every bed gives
//! one [`Row`]: its axis values, its outcome (a profile, or the typed error's kind and
//! message), the profile's summary, and the numbers a study derives from it — the number of
//! layers and the fluidization number (Huan et al. 2004, Table II), the ratio of bottom to peak
//! density, and the local Knudsen number at the floor and at the density peak (eq. (B1) over
//! the pressure scale height; docs/physics/model.md §6). Each bed is solved in the base scene's
//! temperature model; with two temperatures (docs/physics/two-temperature.md) the summary's T is
//! their mean and two columns add T_z and T_x at the floor. Rows are text in a deterministic
//! [`Format`], so sharded ([`Shard`], [`merge`]), resumed ([`ResultsReader`]) and threaded runs
//! write the same bytes.
//!
//! A bed's numerical failure is its row, never an error; [`SweepError`] is bad input only.
//! Running the rows in parallel, progress and files are the CLI's (`granhydro sweep`).
//!
//! ```
//! use granhydro_sweep::{Format, Sweep};
//! let dir = std::env::temp_dir().join(format!("granhydro-sweep-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! std::fs::write(
//!     dir.join("bed.toml"),
//!     "closure = { type = \"garzo-dufty\", restitution = 0.87 }\narea_density = 3.42\nheat_input = 3.4\n",
//! )
//! .unwrap();
//! let text = "base = \"bed.toml\"\n[axes]\nheat_input = { log = [1.0, 10.0], points = 2 }\n";
//! let sweep = Sweep::from_toml(text, &dir.join("sweep.toml")).unwrap();
//! assert_eq!(sweep.len(), 2);
//! let row = sweep.run(1);
//! let line = Format::Csv.render(&sweep, &row);
//! assert!(line.starts_with("1,10,garzo-dufty,profile,fluidized-inversion,"));
//! ```

mod axis;
mod error;
mod format;
mod results;
mod row;
mod shard;
mod spec;

pub use axis::{Axis, AxisSpec, Scale, Value, Values};
pub use error::SweepError;
pub use format::{Format, number, parse_line, split_csv};
pub use results::{ResultsReader, merge};
pub use row::{Cell, Column, Counter, Param, Quantity, Region, Row};
pub use shard::Shard;
pub use spec::{MAX_BEDS, MAX_SAMPLE, Sampling, Sweep};
