//! Rows as text: CSV (a header of names with units, then one line per bed) or JSON Lines (a
//! header object with the columns and their units, then one object per bed). Numbers are
//! written in their shortest exact form, so a row's text depends on the bed alone: sharded,
//! resumed and threaded runs write the same bytes.

use crate::row::{Cell, Column, Row};
use crate::spec::Sweep;
use std::fmt::Write as _;

/// The text format of a sweep's rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Format {
    /// Comma-separated values (RFC 4180 quoting).
    #[default]
    Csv,
    /// JSON Lines.
    Jsonl,
}

impl Format {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Jsonl => "jsonl",
        }
    }

    /// The format of a results file from its header line.
    pub fn of_header(line: &str) -> Format {
        if line.starts_with('{') {
            Format::Jsonl
        } else {
            Format::Csv
        }
    }

    /// The header line (with its newline).
    pub fn header(self, sweep: &Sweep) -> String {
        let columns = sweep.columns();
        match self {
            Format::Csv => {
                let cells: Vec<String> = columns
                    .iter()
                    .map(
                        |&c| match c.unit(sweep).filter(|_| !matches!(c, Column::Axis(_))) {
                            Some(unit) => csv_text(&format!("{} [{unit}]", c.key(sweep))),
                            None => csv_text(c.key(sweep)),
                        },
                    )
                    .collect();
                cells.join(",") + "\n"
            }
            Format::Jsonl => {
                let cells: Vec<String> = columns
                    .iter()
                    .map(|&c| {
                        let unit = c.unit(sweep).map_or("null".to_owned(), json_text);
                        format!("{{\"name\":{},\"unit\":{unit}}}", json_text(c.key(sweep)))
                    })
                    .collect();
                format!(
                    "{{\"granhydro_sweep\":1,\"columns\":[{}]}}\n",
                    cells.join(",")
                )
            }
        }
    }

    /// A row as one line (with its newline).
    pub fn render(self, sweep: &Sweep, row: &Row) -> String {
        self.render_cells(sweep, &sweep.columns(), &row.cells)
    }

    /// Whether `line` (one row with its newline) is a whole row of `sweep`: in CSV as many
    /// cells as the sweep has columns (quoted cells counted as one), in JSON Lines an object
    /// with every column's key. A row cut short but still ending in a newline is not.
    pub fn is_whole(self, sweep: &Sweep, line: &str) -> bool {
        let columns = sweep.columns().len();
        let line = line.strip_suffix('\n').unwrap_or(line);
        match self {
            Format::Csv => {
                let (mut cells, mut quoted) = (1, false);
                for ch in line.chars() {
                    match ch {
                        '"' => quoted = !quoted,
                        ',' if !quoted => cells += 1,
                        _ => {}
                    }
                }
                !quoted && cells == columns
            }
            Format::Jsonl => {
                serde_json::from_str::<serde_json::Map<String, serde_json::Value>>(line)
                    .is_ok_and(|m| m.len() == columns)
            }
        }
    }

    /// The start of the line of bed `index`: its identity cells (bed, axes, closure) and the
    /// separator after them. Every line of that bed starts with exactly this text.
    pub fn key_prefix(self, sweep: &Sweep, index: usize) -> String {
        let (values, closure) = sweep.bed(index);
        let columns: Vec<Column> = sweep.columns().into_iter().filter(|c| c.is_key()).collect();
        let cells: Vec<Cell> = columns
            .iter()
            .map(|c| match c {
                Column::Bed => Cell::Count(index),
                Column::Axis(i) => match &values[*i] {
                    crate::Value::Number(x) => Cell::Number(*x),
                    crate::Value::Name(n) => Cell::Text(n.clone()),
                },
                _ => Cell::Text(sweep.closures[closure].name().to_owned()),
            })
            .collect();
        let mut line = self.render_cells(sweep, &columns, &cells);
        line.pop(); // the newline
        match self {
            Format::Csv => line + ",",
            Format::Jsonl => {
                line.pop(); // the closing brace
                line + ","
            }
        }
    }

    fn render_cells(self, sweep: &Sweep, columns: &[Column], cells: &[Cell]) -> String {
        let mut out = String::with_capacity(512);
        match self {
            Format::Csv => {
                for (k, cell) in cells.iter().enumerate() {
                    if k > 0 {
                        out.push(',');
                    }
                    match cell {
                        Cell::Empty => {}
                        Cell::Text(t) => out.push_str(&csv_text(t)),
                        other => out.push_str(&plain(other)),
                    }
                }
            }
            Format::Jsonl => {
                out.push('{');
                for (k, (col, cell)) in columns.iter().zip(cells).enumerate() {
                    if k > 0 {
                        out.push(',');
                    }
                    let value = match cell {
                        Cell::Empty => "null".to_owned(),
                        Cell::Text(t) => json_text(t),
                        other => plain(other),
                    };
                    let _ = write!(out, "{}:{value}", json_text(col.key(sweep)));
                }
                out.push('}');
            }
        }
        out.push('\n');
        out
    }
}

/// A number, count or flag as text.
fn plain(cell: &Cell) -> String {
    match cell {
        Cell::Count(n) => n.to_string(),
        Cell::Number(x) => number(*x),
        Cell::Bool(b) => b.to_string(),
        Cell::Text(t) => t.clone(),
        Cell::Empty => String::new(),
    }
}

/// A finite number in its shortest exact form: plain decimals from 1e-4 to 1e7, scientific
/// notation (`1.5e-9`) beyond; valid in CSV and JSON alike.
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".to_owned()
    } else if (1e-4..1e7).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A CSV cell: quoted (with doubled quotes) when it holds a comma, quote or line break.
fn csv_text(t: &str) -> String {
    if t.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", t.replace('"', "\"\""))
    } else {
        t.to_owned()
    }
}

/// A JSON string.
fn json_text(t: &str) -> String {
    serde_json::Value::from(t).to_string()
}

/// The cells of one CSV line (RFC 4180 quoting; the line without its newline).
pub fn split_csv(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(ch) = chars.next() {
        let Some(cell) = cells.last_mut() else {
            break;
        };
        match (ch, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(String::new()),
            (c, _) => cell.push(c),
        }
    }
    cells
}

/// The cells of a results line by column key: CSV cells in column order, JSONL values by key
/// (numbers as their JSON text); `None` for an empty cell or null.
pub fn parse_line(format: Format, keys: &[&str], line: &str) -> Option<Vec<Option<String>>> {
    match format {
        Format::Csv => {
            let cells = split_csv(line);
            (cells.len() == keys.len()).then(|| {
                cells
                    .into_iter()
                    .map(|c| Some(c).filter(|c| !c.is_empty()))
                    .collect()
            })
        }
        Format::Jsonl => {
            let object: serde_json::Map<String, serde_json::Value> =
                serde_json::from_str(line).ok()?;
            Some(
                keys.iter()
                    .map(|k| match object.get(*k) {
                        None | Some(serde_json::Value::Null) => None,
                        Some(serde_json::Value::String(s)) => Some(s.clone()),
                        Some(v) => Some(v.to_string()),
                    })
                    .collect(),
            )
        }
    }
}
