//! Reading a sweep's results back: a partial run to resume, shard outputs to merge. Every line
//! is checked against the sweep: the header must be the sweep's, and each row must be the bed
//! expected at its place (its identity cells: bed index, axis values, closure).

use crate::SweepError;
use crate::format::Format;
use crate::spec::Sweep;
use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// A results file being read, line by line (memory stays flat in the number of rows).
pub struct ResultsReader {
    path: PathBuf,
    reader: BufReader<File>,
    format: Format,
    /// Lines read (header included).
    lines: usize,
    /// Bytes of the header and the complete rows taken so far.
    offset: u64,
    /// A complete line read but not yet taken.
    pending: Option<String>,
    /// Whether the file ended in a line without its newline (a run killed mid-write).
    torn: bool,
}

impl ResultsReader {
    /// Opens a results file and checks that its header is the sweep's (in either format).
    pub fn open(sweep: &Sweep, path: &Path) -> Result<ResultsReader, SweepError> {
        let file = granhydro_experiment::table::open_input(path).map_err(|e| SweepError::Read {
            what: "results file",
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        let mut reader = ResultsReader {
            path: path.to_owned(),
            reader: BufReader::new(file),
            format: Format::Csv,
            lines: 0,
            offset: 0,
            pending: None,
            torn: false,
        };
        let header = reader
            .read_line()?
            .ok_or_else(|| reader.error("has no header line: it is not the output of a sweep"))?;
        reader.format = Format::of_header(&header);
        if header != reader.format.header(sweep) {
            return Err(reader.error(
                "has a header that is not this sweep's (other axes, closures or columns): \
                 it belongs to another sweep",
            ));
        }
        reader.offset = header.len() as u64;
        Ok(reader)
    }

    fn error(&self, message: &str) -> SweepError {
        SweepError::Results {
            path: self.path.clone(),
            message: message.to_owned(),
        }
    }

    /// The next complete line with its newline; `None` at the end or at a torn last line.
    fn read_line(&mut self) -> Result<Option<String>, SweepError> {
        let mut line = String::new();
        let n = self
            .reader
            .read_line(&mut line)
            .map_err(|e| SweepError::Read {
                what: "results file",
                path: self.path.clone(),
                message: e.to_string(),
            })?;
        if n == 0 {
            return Ok(None);
        }
        if !line.ends_with('\n') {
            self.torn = true;
            return Ok(None);
        }
        self.lines += 1;
        Ok(Some(line))
    }

    /// The format of the file.
    pub fn format(&self) -> Format {
        self.format
    }

    /// Bytes of the header and of the rows taken so far: where a resumed run appends.
    pub fn offset(&self) -> u64 {
        self.offset
    }

    /// Whether the file ended in a torn line (dropped: its bed is run again).
    pub fn torn(&self) -> bool {
        self.torn
    }

    /// Whether the next row is bed `index`'s (false at the end).
    pub fn next_is(&mut self, sweep: &Sweep, index: usize) -> Result<bool, SweepError> {
        if self.pending.is_none() {
            self.pending = self.read_line()?;
        }
        Ok(self
            .pending
            .as_deref()
            .is_some_and(|l| l.starts_with(&self.format.key_prefix(sweep, index))))
    }

    /// The next row, which must be bed `index`'s; `None` at the end of the file.
    pub fn take(&mut self, sweep: &Sweep, index: usize) -> Result<Option<String>, SweepError> {
        if !self.next_is(sweep, index)? {
            return match self.pending {
                None => Ok(None),
                Some(_) => Err(self.error(&format!(
                    "line {} is not bed {index} of this sweep, which belongs there: the file \
                     belongs to another sweep or shard",
                    self.lines
                ))),
            };
        }
        let line = self.pending.take();
        self.check_whole(sweep, line.as_deref())?;
        self.offset += line.as_ref().map_or(0, |l| l.len() as u64);
        Ok(line)
    }

    /// An error unless `line` is a whole row (every cell there: `Format::is_whole`).
    fn check_whole(&self, sweep: &Sweep, line: Option<&str>) -> Result<(), SweepError> {
        match line {
            Some(l) if !self.format.is_whole(sweep, l) => Err(self.error(&format!(
                "line {} is cut short or damaged: it does not hold the {} cells of a row of \
                 this sweep; run the sweep (or its shard) again",
                self.lines,
                sweep.columns().len()
            ))),
            _ => Ok(()),
        }
    }

    /// The next row, whichever bed it is (for reading finished results); `None` at the end.
    pub fn next_row(&mut self) -> Result<Option<String>, SweepError> {
        let line = match self.pending.take() {
            Some(l) => Some(l),
            None => self.read_line()?,
        };
        self.offset += line.as_ref().map_or(0, |l| l.len() as u64);
        Ok(line)
    }

    /// Whether the whole file has been taken.
    pub fn at_end(&mut self) -> Result<bool, SweepError> {
        if self.pending.is_none() {
            self.pending = self.read_line()?;
        }
        Ok(self.pending.is_none() && !self.torn)
    }
}

/// Merges the outputs of the N shards of a sweep (in any order) into the unsharded result:
/// the header, then every bed in order, each taken from the shard that holds it. Returns the
/// number of rows written; fails if a part is missing, incomplete, from another sweep or shard
/// count, or in another format than the first.
pub fn merge(sweep: &Sweep, parts: &[PathBuf], out: &mut impl Write) -> Result<usize, SweepError> {
    let mut readers = parts
        .iter()
        .map(|p| ResultsReader::open(sweep, p))
        .collect::<Result<Vec<_>, _>>()?;
    let Some(format) = readers.first().map(ResultsReader::format) else {
        return Err(SweepError::field(
            "PARTS",
            "is empty",
            "give the output of every shard",
        ));
    };
    if let Some(r) = readers.iter().find(|r| r.format() != format) {
        return Err(r.error("is in another format than the first part"));
    }
    let n = readers.len();
    let write_error = |e: std::io::Error| SweepError::Write {
        message: e.to_string(),
    };
    out.write_all(format.header(sweep).as_bytes())
        .map_err(write_error)?;
    // by_residue[r]: the part holding the beds k with k mod n = r
    let mut by_residue: Vec<Option<usize>> = vec![None; n];
    for k in 0..sweep.len() {
        let r = k % n;
        if by_residue[r].is_none() {
            let mut found = None;
            for (j, reader) in readers.iter_mut().enumerate() {
                if !by_residue.contains(&Some(j)) && reader.next_is(sweep, k)? {
                    found = Some(j);
                    break;
                }
            }
            by_residue[r] = Some(found.ok_or_else(|| {
                SweepError::field(
                    "PARTS",
                    format!("hold no bed {k} (shard {}/{n})", r + 1),
                    format!("give the outputs of all {n} shards of one run with --shard I/{n}"),
                )
            })?);
        }
        let j = by_residue[r].unwrap_or(0);
        let line = readers[j].take(sweep, k)?.ok_or_else(|| {
            readers[j].error(&format!(
                "ends before bed {k}: the shard did not finish (run it again with --resume)"
            ))
        })?;
        out.write_all(line.as_bytes()).map_err(write_error)?;
    }
    for reader in &mut readers {
        if !reader.at_end()? {
            return Err(reader.error(
                "has rows beyond the sweep's beds: it belongs to another sweep or shard count",
            ));
        }
    }
    Ok(sweep.len())
}
