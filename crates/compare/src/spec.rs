//! The report file: where the simulations and their outputs are, the groups of beds, and the
//! fit's settings (the crate docs show every key).

use crate::CompareError;
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct ReportFile {
    #[serde(default = "default_simulations")]
    simulations: PathBuf,
    #[serde(default = "default_data")]
    data: PathBuf,
    #[serde(default = "default_knudsen_max")]
    knudsen_max: f64,
    #[serde(default = "default_start_restitution")]
    start_restitution: f64,
    #[serde(default)]
    closures: Option<Vec<String>>,
    group: Vec<GroupFile>,
    #[serde(default)]
    nmr: Option<BedList>,
    #[serde(default)]
    seeds: Option<BedList>,
    #[serde(default)]
    notes: Option<PathBuf>,
}

fn default_simulations() -> PathBuf {
    "sim".into()
}
fn default_data() -> PathBuf {
    "data".into()
}
/// The default bound on the local Knudsen number of a fitted height.
fn default_knudsen_max() -> f64 {
    0.5
}
fn default_start_restitution() -> f64 {
    0.9
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct GroupFile {
    name: String,
    #[serde(default)]
    title: Option<String>,
    beds: Vec<String>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct BedList {
    beds: Vec<String>,
}

/// A group of beds fitted jointly (one shared ε).
#[derive(Clone, Debug, PartialEq)]
pub struct GroupSpec {
    /// Its name: the stem of its figure and the directory of its study files.
    pub name: String,
    /// Its title (default: the name).
    pub title: String,
    /// The beds, by name.
    pub beds: Vec<String>,
}

/// A checked report file, its paths resolved against the file's directory.
#[derive(Clone, Debug, PartialEq)]
pub struct ReportSpec {
    /// The report file (named in errors).
    pub source: PathBuf,
    /// `simulations/NAME.toml`: the simulation file of bed NAME.
    pub simulations: PathBuf,
    /// `data/NAME/`: its `granhydro simulate --output`.
    pub data: PathBuf,
    /// The fit's upper bound on the local Knudsen number.
    pub knudsen_max: f64,
    /// Start value of the fitted ε.
    pub start_restitution: f64,
    /// The closures compared (default: every registered closure).
    pub closures: Vec<String>,
    /// The groups.
    pub groups: Vec<GroupSpec>,
    /// The beds of the NMR series (empty: none).
    pub nmr: Vec<String>,
    /// Two runs of one bed with different seeds; the second is read with the first's
    /// simulation file.
    pub seeds: Option<(String, String)>,
    /// The notes appended to REPORT.md.
    pub notes: Option<PathBuf>,
}

/// Why `name` cannot be a file name of the report's outputs, if it cannot: it must be a plain
/// name (not empty, not `.` or `..`, without a path separator or a control character).
fn plain_name_error(name: &str) -> Option<&'static str> {
    if name.is_empty() {
        Some("is empty")
    } else if name == "." || name == ".." {
        Some("names a directory")
    } else if name.contains(['/', '\\']) {
        Some("contains a path separator")
    } else if name.chars().any(char::is_control) {
        Some("contains a control character")
    } else {
        None
    }
}

impl ReportSpec {
    /// Reads and checks a report file.
    pub fn load(path: &Path) -> Result<ReportSpec, CompareError> {
        let text = granhydro_experiment::table::read_settings(path)
            .map_err(|e| bad(path, format!("cannot read: {e}")))?;
        ReportSpec::from_toml(&text, path)
    }

    /// Checks the text of a report file; `path` is where it is (its directory resolves the
    /// relative paths, and errors name it).
    pub fn from_toml(text: &str, path: &Path) -> Result<ReportSpec, CompareError> {
        let file: ReportFile = toml::from_str(text).map_err(|e| bad(path, e))?;
        if !(file.knudsen_max > 0.0 && file.knudsen_max.is_finite()) {
            return Err(bad(path, "knudsen_max must be a positive number"));
        }
        if !(file.start_restitution > 0.0 && file.start_restitution <= 1.0) {
            return Err(bad(path, "start_restitution must lie in (0, 1]"));
        }
        if file.group.is_empty() || file.group.iter().any(|g| g.beds.is_empty()) {
            return Err(bad(path, "give at least one [[group]], each with beds"));
        }
        let seeds = match file.seeds {
            Some(l) if l.beds.len() == 2 => Some((l.beds[0].clone(), l.beds[1].clone())),
            Some(_) => return Err(bad(path, "[seeds] beds: give two runs of one bed")),
            None => None,
        };
        let groups: Vec<GroupSpec> = file
            .group
            .into_iter()
            .map(|g| GroupSpec {
                title: g.title.unwrap_or_else(|| g.name.clone()),
                name: g.name,
                beds: g.beds,
            })
            .collect();
        check_names(path, &groups)?;
        let base = path.parent().unwrap_or(Path::new("."));
        Ok(ReportSpec {
            source: path.to_path_buf(),
            simulations: base.join(&file.simulations),
            data: base.join(&file.data),
            knudsen_max: file.knudsen_max,
            start_restitution: file.start_restitution,
            closures: file.closures.unwrap_or_else(|| {
                granhydro_closures::registered()
                    .iter()
                    .map(|c| c.name.to_owned())
                    .collect()
            }),
            groups,
            nmr: file.nmr.map(|l| l.beds).unwrap_or_default(),
            seeds,
            notes: file.notes.map(|n| base.join(n)),
        })
    }

    /// The files the report reads: the report file, its notes and each bed's simulation file
    /// (the outputs' directories under [`ReportSpec::data`] besides).
    pub fn inputs(&self) -> Vec<PathBuf> {
        let mut out = vec![self.source.clone()];
        out.extend(self.notes.clone());
        let beds = self.groups.iter().flat_map(|g| &g.beds).chain(&self.nmr);
        out.extend(beds.map(|b| self.simulations.join(format!("{b}.toml"))));
        out
    }
}

/// Group and bed names become output file names (`fits/GROUP/BED.csv`): each must be plain,
/// and no group may be named twice.
fn check_names(path: &Path, groups: &[GroupSpec]) -> Result<(), CompareError> {
    for (i, g) in groups.iter().enumerate() {
        if let Some(why) = plain_name_error(&g.name) {
            return Err(bad(
                path,
                format!(
                    "group name `{}` {why}: it names the group's directory under fits/ and its \
                     figure, so give a plain file name (letters, digits, `-`, `_`, `.`)",
                    g.name.escape_debug()
                ),
            ));
        }
        if groups[..i].iter().any(|o| o.name == g.name) {
            return Err(bad(path, format!("group `{}` is named twice", g.name)));
        }
        for b in &g.beds {
            if let Some(why) = plain_name_error(b) {
                return Err(bad(
                    path,
                    format!(
                        "group `{}`: bed name `{}` {why}: it names the bed's data file under \
                         fits/, so give a plain file name",
                        g.name,
                        b.escape_debug()
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn bad(spec: &Path, message: impl std::fmt::Display) -> CompareError {
    CompareError::Input(format!("{}: {message}", spec.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const GROUP: &str = "[[group]]\nname = \"g\"\nbeds = [\"a\"]\n";

    #[test]
    fn defaults_and_paths_resolve_against_the_file() {
        let s = ReportSpec::from_toml(GROUP, Path::new("dir/report.toml")).unwrap();
        assert_eq!(s.simulations, Path::new("dir/sim"));
        assert_eq!(s.data, Path::new("dir/data"));
        assert_eq!(s.knudsen_max, 0.5);
        assert_eq!(s.start_restitution, 0.9);
        assert_eq!(s.groups[0].title, "g");
        assert!(s.closures.len() >= 5, "{:?}", s.closures);
        assert_eq!(
            s.inputs(),
            vec![PathBuf::from("dir/report.toml"), "dir/sim/a.toml".into()]
        );
    }

    #[test]
    fn names_that_would_leave_the_output_directory_are_refused() {
        for name in ["", ".", "..", "../../escape", "/abs", "a\\b", "tab\there"] {
            let text = format!("[[group]]\nname = {name:?}\nbeds = [\"a\"]\n");
            let e = ReportSpec::from_toml(&text, Path::new("r.toml")).unwrap_err();
            assert!(e.to_string().contains("plain file name"), "{name:?}: {e}");
            let text = format!("[[group]]\nname = \"g\"\nbeds = [{name:?}]\n");
            let e = ReportSpec::from_toml(&text, Path::new("r.toml")).unwrap_err();
            assert!(e.to_string().contains("bed name"), "{name:?}: {e}");
        }
        let twice = format!("{GROUP}{GROUP}");
        let e = ReportSpec::from_toml(&twice, Path::new("r.toml")).unwrap_err();
        assert!(e.to_string().contains("named twice"), "{e}");
    }

    #[test]
    fn bad_settings_say_what_is_valid() {
        let cases = [
            ("knudsen_max = -1\n", "positive"),
            ("start_restitution = 1.5\n", "(0, 1]"),
            ("[seeds]\nbeds = [\"a\"]\n", "two runs"),
        ];
        for (head, want) in cases {
            let text = if head.starts_with('[') {
                format!("{GROUP}{head}")
            } else {
                format!("{head}{GROUP}")
            };
            let e = ReportSpec::from_toml(&text, Path::new("r.toml")).unwrap_err();
            assert!(e.to_string().contains(want), "{head}: {e}");
        }
        let e = ReportSpec::from_toml("group = []\n", Path::new("r.toml")).unwrap_err();
        assert!(e.to_string().contains("at least one [[group]]"), "{e}");
    }
}
