//! The CSV form of a sweep table: a header of column names, then one line per row (`\n` ends
//! every line). f64 as the shortest text that parses back to the same bits (see [`number`]:
//! Rust's `{}`, or `{:e}` for magnitudes below 1e-4 or from 1e16 on; `NaN`, `inf`, `-inf`),
//! u64 as decimal, bools `true`/`false`, None as an empty field; the csv crate
//! quotes a field when it must. CSV stores neither types nor meta: reading infers the types (see
//! [`infer`]) and gives an empty meta. A present empty string reads back as None.

use std::collections::BTreeMap;
use std::path::Path;

use super::{Column, Table, Values, RUN};
use crate::error::{Error, Location, Result};

/// What to try when a CSV file is not a loopsim table.
const HELP: &str = "give a .csv file written by `loopsim sweep` (a header with `run` first, \
                    then one line per run, every line with as many fields as the header)";

/// Writes `table` to `path` as CSV (see the module doc).
pub(super) fn write(table: &Table, path: &Path) -> Result<()> {
    table.check(path)?;
    let file = std::fs::File::create(path).map_err(|e| Error::io("write", path, e))?;
    let out = encode(table, std::io::BufWriter::new(file)).map_err(|e| match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::io("write", path, io),
        kind => Error::input(
            Location::file(path),
            format!("could not encode the table as CSV: {kind:?}"),
            "this is a bug in loopsim; please report it with the sweep file",
        ),
    })?;
    out.into_inner()
        .map_err(|e| Error::io("write", path, e.into_error()))?;
    Ok(())
}

/// `table` as CSV, written to `out` (flushed).
fn encode<W: std::io::Write>(table: &Table, out: W) -> std::result::Result<W, csv::Error> {
    let mut writer = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(out);
    writer.write_record(table.columns.iter().map(|c| c.name.as_str()))?;
    for row in 0..table.rows() {
        writer.write_record(table.columns.iter().map(|c| field(&c.values, row)))?;
    }
    writer
        .into_inner()
        .map_err(|e| csv::Error::from(e.into_error()))
}

/// The text of row `row` of a column; empty for None.
fn field(values: &Values, row: usize) -> String {
    match values {
        Values::U64(v) => v[row].map(|x| x.to_string()),
        Values::F64(v) => v[row].map(number),
        Values::Bool(v) => v[row].map(|x| x.to_string()),
        Values::Str(v) => v[row].clone(),
    }
    .unwrap_or_default()
}

/// The text of an f64: Rust's `{}` (positional, the shortest digits that parse back to the same
/// bits) for 0 and magnitudes in [1e-4, 1e16), else Rust's `{:e}` (the same shortest digits with
/// an exponent: `1e-300`, not 301 characters of `0.000…1`). The switch points are those of
/// Python's `repr(float)`; both forms are read by `str::parse::<f64>`, spreadsheets and pandas.
fn number(x: f64) -> String {
    let magnitude = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e16).contains(&magnitude) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Reads the CSV table at `path`, infers its types (see [`infer`]) and checks it.
pub(super) fn read(path: &Path) -> Result<Table> {
    let bytes = std::fs::read(path).map_err(|e| Error::io("read", path, e))?;
    let (names, cells) = parse(&bytes).map_err(|(line, message)| {
        let mut location = Location::file(path);
        location.line = line;
        Error::input(location, message, HELP)
    })?;
    let columns = names
        .into_iter()
        .zip(cells)
        .map(|(name, cells)| {
            let values = infer(&name, &cells);
            Column::new(name, values)
        })
        .collect::<Vec<_>>();
    let table = Table {
        columns,
        meta: BTreeMap::new(),
    };
    check_run_parsed(&table, path)?;
    table.check(path)?;
    Ok(table)
}

/// The header's names and each column's cells (None for an empty field), or the 1-based line
/// and what is wrong.
type Parsed = (Vec<String>, Vec<Vec<Option<String>>>);

/// Splits `bytes` into the header and the columns' cells; every line must have as many fields
/// as the header.
fn parse(bytes: &[u8]) -> std::result::Result<Parsed, (Option<usize>, String)> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(false)
        .from_reader(bytes);
    let names: Vec<String> = reader
        .headers()
        .map_err(csv_error)?
        .iter()
        .map(String::from)
        .collect();
    if names.is_empty() || names == [""] {
        return Err((Some(1), "the file has no header line".to_string()));
    }
    let mut cells = vec![Vec::new(); names.len()];
    for record in reader.records() {
        let record = record.map_err(csv_error)?;
        for (column, text) in cells.iter_mut().zip(record.iter()) {
            column.push((!text.is_empty()).then(|| text.to_string()));
        }
    }
    Ok((names, cells))
}

/// The line and message of a csv crate error (ragged line, invalid UTF-8).
fn csv_error(e: csv::Error) -> (Option<usize>, String) {
    let line = e.position().map(|p| p.line() as usize);
    let message = match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("this line has {len} fields, the header has {expected_len}"),
        _ => format!("not a CSV table: {e}"),
    };
    (line, message)
}

/// The type of a column from its cells: `run` is U64 (a cell that is no u64 stays None and is
/// reported by the caller); else Bool when every present cell is `true`/`false`, else F64 when
/// every present cell parses as f64 (Rust's `str::parse`, which reads `NaN`, `inf`, `-inf`), else
/// Str. A column without any present cell is F64 of None.
pub(super) fn infer(name: &str, cells: &[Option<String>]) -> Values {
    let present = || cells.iter().flatten();
    if name == RUN {
        return Values::U64(parse_all(cells));
    }
    if present().next().is_none() {
        return Values::F64(vec![None; cells.len()]);
    }
    if present().all(|s| s.parse::<bool>().is_ok()) {
        return Values::Bool(parse_all(cells));
    }
    if present().all(|s| s.parse::<f64>().is_ok()) {
        return Values::F64(parse_all(cells));
    }
    Values::Str(cells.to_vec())
}

/// Each cell parsed as `T` (None when empty or unparsable).
fn parse_all<T: std::str::FromStr>(cells: &[Option<String>]) -> Vec<Option<T>> {
    cells
        .iter()
        .map(|c| c.as_deref().and_then(|s| s.parse().ok()))
        .collect()
}

/// An error naming the first data line whose `run` field is not a u64 (the header is line 1).
fn check_run_parsed(table: &Table, path: &Path) -> Result<()> {
    let Some(Column {
        name,
        values: Values::U64(runs),
    }) = table.columns.first()
    else {
        return Ok(());
    };
    if name != RUN {
        return Ok(());
    }
    match runs.iter().position(Option::is_none) {
        None => Ok(()),
        Some(row) => Err(Error::input(
            Location::at(path, row + 2, 1),
            format!("the `{RUN}` field of this line is not a run index (a u64)"),
            HELP,
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cells(texts: &[&str]) -> Vec<Option<String>> {
        texts
            .iter()
            .map(|t| (!t.is_empty()).then(|| t.to_string()))
            .collect()
    }

    #[test]
    fn types_are_inferred_as_documented() {
        assert_eq!(
            infer(RUN, &cells(&["0", "7"])),
            Values::U64(vec![Some(0), Some(7)])
        );
        assert_eq!(
            infer("b", &cells(&["true", "", "false"])),
            Values::Bool(vec![Some(true), None, Some(false)])
        );
        assert_eq!(infer("e", &cells(&["", ""])), Values::F64(vec![None, None]));
        assert_eq!(
            infer("s", &cells(&["1", "x"])),
            Values::Str(cells(&["1", "x"]))
        );
        assert_eq!(
            infer("t", &cells(&["true", "1"])),
            Values::Str(cells(&["true", "1"]))
        );
        let Values::F64(f) = infer("f", &cells(&["NaN", "inf", "-inf", "-0", "1e-300", ""])) else {
            panic!("not f64");
        };
        assert!(f[0].is_some_and(f64::is_nan));
        assert_eq!(f[1..3], [Some(f64::INFINITY), Some(f64::NEG_INFINITY)]);
        assert!(f[3].is_some_and(|x| x == 0.0 && x.is_sign_negative()));
        assert_eq!(f[4..], [Some(1e-300), None]);
    }

    #[test]
    fn fields_print_shortest_round_trip_f64() {
        let v = Values::F64(vec![
            Some(0.1 + 0.2),
            Some(-0.0),
            Some(f64::NAN),
            Some(f64::NEG_INFINITY),
            None,
            Some(1.0),
            Some(1e-4),
            Some(-9.999e-5),
            Some(1e16),
            Some(9_999_999_999_999_998.0),
            Some(-1e-300),
            Some(f64::MIN_POSITIVE / 4.0),
        ]);
        let texts: Vec<String> = (0..v.len()).map(|i| field(&v, i)).collect();
        let expected = [
            "0.30000000000000004",
            "-0",
            "NaN",
            "-inf",
            "",
            "1",
            "0.0001",
            "-9.999e-5",
            "1e16",
            "9999999999999998",
            "-1e-300",
            "5.562684646268003e-309",
        ];
        assert_eq!(texts, expected);
        for (i, text) in texts.iter().enumerate().filter(|(i, _)| *i != 2 && *i != 4) {
            let x: f64 = text.parse().unwrap_or(f64::NAN);
            assert_eq!(Some(x.to_bits()), v_bits(&v, i), "{text}");
        }
    }

    fn v_bits(v: &Values, i: usize) -> Option<u64> {
        match v {
            Values::F64(x) => x[i].map(f64::to_bits),
            _ => None,
        }
    }

    #[test]
    fn ragged_lines_name_their_line() {
        let err = parse(b"run,x\n0,1\n1\n2,3\n").err();
        assert_eq!(
            err,
            Some((
                Some(3),
                "this line has 1 fields, the header has 2".to_string()
            ))
        );
    }
}
