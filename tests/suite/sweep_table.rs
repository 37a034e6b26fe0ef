//! The sweep result table through real files: Parquet and CSV round trips, byte-identical output
//! of a table merged from shards, merge errors, and bad files that must give errors, not panics.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use loopsim::sweep::table::{Column, Table, Values, META_RUNS, META_SHARD, RUN};

/// 30 runs with every column type, missing values, and f64 values whose bits must survive.
fn sweep_table() -> Table {
    let rows = 30u64;
    let special = [
        -0.0,
        1e-300,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.1 + 0.2,
    ];
    let theta = (0..rows)
        .map(|i| {
            (i % 7 != 3).then(|| {
                special
                    .get(i as usize)
                    .copied()
                    .unwrap_or(i as f64 * 0.37 - 2.0)
            })
        })
        .collect();
    let settle = (0..rows)
        .map(|i| (i % 5 != 0).then_some(1.25e-3 * i as f64))
        .collect();
    let passed = (0..rows).map(|i| (i != 11).then_some(i % 4 != 1)).collect();
    let error = (0..rows)
        .map(|i| (i % 4 == 1).then(|| format!("diverged at step {i}, \"theta\" > 3.2")))
        .collect();
    let seed = (0..rows).map(|i| Some(1000 + 17 * i)).collect();
    let mut meta = BTreeMap::new();
    meta.insert(META_RUNS.to_string(), rows.to_string());
    meta.insert("loopsim.sweep.digest".to_string(), "9f2c".to_string());
    Table {
        columns: vec![
            Column::new(RUN, Values::U64((0..rows).map(Some).collect())),
            Column::new("initial.theta", Values::F64(theta)),
            Column::new("physics.final.theta, rad", Values::F64(settle)),
            Column::new("passed", Values::Bool(passed)),
            Column::new("error", Values::Str(error)),
            Column::new("seed", Values::U64(seed)),
        ],
        meta,
    }
}

/// Shard k (0-based) of 3, interleaved: rows i with i % 3 == k, labelled "k+1/3".
fn shard(table: &Table, k: usize) -> Table {
    let mut shard = table.filter_rows(|i| i % 3 == k);
    shard
        .meta
        .insert(META_SHARD.to_string(), format!("{}/3", k + 1));
    shard
}

/// The f64 columns as bit patterns, so that NaN == NaN and -0.0 != 0.0.
fn bits(table: &Table) -> Vec<Vec<Option<u64>>> {
    let f64_bits = |v: &Vec<Option<f64>>| v.iter().map(|x| x.map(f64::to_bits)).collect();
    table
        .columns
        .iter()
        .filter_map(|c| match &c.values {
            Values::F64(v) => Some(f64_bits(v)),
            _ => None,
        })
        .collect()
}

/// `table` with its f64 columns blanked, for comparing the rest with ==.
fn without_f64(table: &Table) -> Table {
    let mut t = table.clone();
    for c in &mut t.columns {
        if let Values::F64(v) = &mut c.values {
            v.iter_mut().for_each(|x| *x = x.map(|_| 0.0));
        }
    }
    t
}

fn assert_same(a: &Table, b: &Table) {
    assert_eq!(bits(a), bits(b), "f64 bits differ");
    assert_eq!(without_f64(a), without_f64(b));
}

fn error_text<T: std::fmt::Debug>(r: loopsim::Result<T>) -> String {
    match r {
        Ok(v) => panic!("expected an error, got {v:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn parquet_round_trip_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sweep.parquet");
    let table = sweep_table();
    table.write_parquet(&path).unwrap();
    let back = Table::read_parquet(&path).unwrap();
    assert_same(&table, &back);
    assert_eq!(back.meta, table.meta);
    // None and NaN stay distinct.
    let Values::F64(theta) = &back.column("initial.theta").unwrap().values else {
        panic!("initial.theta is not f64");
    };
    assert!(theta[2].is_some_and(f64::is_nan));
    assert_eq!(theta[3], None);
}

#[test]
fn csv_round_trip_keeps_values_and_infers_types() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sweep.csv");
    let table = sweep_table();
    table.write_csv(&path).unwrap();
    let back = Table::read_csv(&path).unwrap();
    assert!(back.meta.is_empty(), "CSV stores no meta");
    assert_eq!(bits(&back)[..2], bits(&table)[..2]);
    let types: Vec<&str> = back.columns.iter().map(|c| c.values.type_name()).collect();
    // `seed` is u64 in the table but an integer column of CSV reads as f64 (see read_csv).
    assert_eq!(types, ["u64", "f64", "f64", "bool", "str", "f64"]);
    for name in ["passed", "error"] {
        assert_eq!(back.column(name), table.column(name));
    }
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("run,initial.theta,\"physics.final.theta, rad\",passed,error,seed")
    );
    assert_eq!(lines.next(), Some("0,-0,,true,,1000"));
    assert_eq!(
        lines.next(),
        Some("1,1e-300,0.00125,false,\"diverged at step 1, \"\"theta\"\" > 3.2\",1017")
    );
    assert_eq!(lines.next(), Some("2,NaN,0.0025,true,,1034"));
    assert_eq!(lines.next(), Some("3,,0.00375,true,,1051"));
    assert_eq!(lines.next(), Some("4,-inf,0.005,true,,1068"));
}

/// Writes each of the 3 shards of `table` with `write`, reads them back with `read`, merges.
fn merged_from_shards(
    dir: &Path,
    table: &Table,
    ext: &str,
    write: fn(&Table, &Path) -> loopsim::Result<()>,
    read: fn(&Path) -> loopsim::Result<Table>,
) -> Table {
    let shards: Vec<(PathBuf, Table)> = (0..3)
        .map(|k| {
            let path = dir.join(format!("shard{}.{ext}", k + 1));
            write(&shard(table, k), &path).unwrap();
            let back = read(&path).unwrap();
            (path, back)
        })
        .collect();
    Table::merge(shards).unwrap()
}

#[test]
fn parquet_of_merged_shards_is_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let table = sweep_table();
    let direct = dir.path().join("direct.parquet");
    table.write_parquet(&direct).unwrap();
    let merged = merged_from_shards(
        dir.path(),
        &table,
        "parquet",
        Table::write_parquet,
        Table::read_parquet,
    );
    assert_same(&merged, &table);
    assert_eq!(merged.meta, table.meta, "the shard label is dropped");
    let again = dir.path().join("merged.parquet");
    merged.write_parquet(&again).unwrap();
    assert_eq!(
        std::fs::read(&direct).unwrap(),
        std::fs::read(&again).unwrap()
    );
    // And writing the same table twice gives the same bytes.
    let twice = dir.path().join("twice.parquet");
    table.write_parquet(&twice).unwrap();
    assert_eq!(
        std::fs::read(&direct).unwrap(),
        std::fs::read(&twice).unwrap()
    );
}

#[test]
fn csv_of_merged_shards_is_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let table = sweep_table();
    let direct = dir.path().join("direct.csv");
    table.write_csv(&direct).unwrap();
    let merged = merged_from_shards(dir.path(), &table, "csv", Table::write_csv, Table::read_csv);
    let again = dir.path().join("merged.csv");
    merged.write_csv(&again).unwrap();
    assert_eq!(
        std::fs::read_to_string(&direct).unwrap(),
        std::fs::read_to_string(&again).unwrap()
    );
}

#[test]
fn a_column_missing_in_one_csv_shard_takes_the_others_type() {
    // Shard 1 holds only runs without an error: its `error` column is empty and reads as f64.
    let dir = tempfile::tempdir().unwrap();
    let table = sweep_table().filter_rows(|i| i < 6);
    let mut no_errors = table.filter_rows(|i| i % 4 != 1);
    no_errors.meta.clear();
    let mut errors = table.filter_rows(|i| i % 4 == 1);
    errors.meta.clear();
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    no_errors.write_csv(&a).unwrap();
    errors.write_csv(&b).unwrap();
    let read_a = Table::read_csv(&a).unwrap();
    assert_eq!(read_a.column("error").unwrap().values.type_name(), "f64");
    let merged =
        Table::merge(vec![(a, read_a), (b.clone(), Table::read_csv(&b).unwrap())]).unwrap();
    assert_eq!(merged.column("error"), table.column("error"));
}

fn parquet_shards(dir: &Path, table: &Table, which: &[usize]) -> Vec<(PathBuf, Table)> {
    which
        .iter()
        .map(|&k| {
            let path = dir.join(format!("s{}.parquet", k + 1));
            shard(table, k).write_parquet(&path).unwrap();
            let back = Table::read_parquet(&path).unwrap();
            (path, back)
        })
        .collect()
}

#[test]
fn a_missing_shard_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let shards = parquet_shards(dir.path(), &sweep_table(), &[0, 2]);
    let m = error_text(Table::merge(shards));
    assert!(
        m.contains("s1.parquet: the files given hold 20 of the sweep's 30 runs"),
        "{m}"
    );
    assert!(
        m.contains("missing runs: 1, 4, 7, 10, 13, … (10 in all)"),
        "{m}"
    );
    assert!(m.contains("not given: 2/3"), "{m}");
}

#[test]
fn a_duplicated_shard_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut shards = parquet_shards(dir.path(), &sweep_table(), &[0, 1, 2]);
    let again = dir.path().join("again.parquet");
    std::fs::copy(&shards[1].0, &again).unwrap();
    shards.push((again, shards[1].1.clone()));
    let m = error_text(Table::merge(shards));
    assert!(
        m.starts_with(&format!(
            "{}: runs held twice: 1 (in ",
            dir.path().join("again.parquet").display()
        )),
        "{m}"
    );
    assert!(m.contains("s2.parquet and "), "{m}");
    assert!(m.contains("(10 in all)"), "{m}");
}

#[test]
fn shards_of_different_sweeps_or_shapes_do_not_merge() {
    let dir = tempfile::tempdir().unwrap();
    let table = sweep_table();
    let mut shards = parquet_shards(dir.path(), &table, &[0, 1, 2]);
    shards[2]
        .1
        .meta
        .insert("loopsim.sweep.digest".into(), "0000".into());
    let m = error_text(Table::merge(shards.clone()));
    assert!(
        m.contains("s3.parquet: meta `loopsim.sweep.digest` is \"0000\" here but \"9f2c\" in"),
        "{m}"
    );
    shards[2].1 = shard(&table, 2);
    shards[2].1.columns[3].values = Values::Str(vec![Some("yes".into()); 10]);
    let m = error_text(Table::merge(shards.clone()));
    assert!(
        m.contains("s3.parquet: column `passed` holds str here but bool in"),
        "{m}"
    );
    shards[2].1.columns.pop();
    let m = error_text(Table::merge(shards));
    assert!(m.contains("s3.parquet: this table has 5 columns"), "{m}");
    assert!(error_text(Table::merge(vec![])).contains("no shard tables"));
}

/// An error of `read_parquet` must name the file and be an input error (exit code 2).
fn assert_named(path: &Path, e: &loopsim::Error) {
    assert!(
        e.to_string().starts_with(&path.display().to_string()),
        "{e}"
    );
    assert_eq!(e.exit_code(), 2, "{e}");
}

#[test]
fn bad_files_give_input_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.parquet");
    sweep_table().write_parquet(&good).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let cut: [(&str, Vec<u8>); 5] = [
        ("empty.parquet", vec![]),
        ("text.parquet", b"run,x\n0,1\n".to_vec()),
        ("head.parquet", bytes[..bytes.len() / 2].to_vec()),
        ("tail.parquet", bytes[bytes.len() / 2..].to_vec()),
        ("footless.parquet", bytes[..bytes.len() - 9].to_vec()),
    ];
    for (name, content) in cut {
        let path = dir.path().join(name);
        std::fs::write(&path, content).unwrap();
        assert_named(&path, &Table::read_parquet(&path).unwrap_err());
    }
    // Every byte flipped in turn, two ways (data pages, page headers, the footer's thrift): a
    // flip inside a value may still read, but no flip may panic.
    let path = dir.path().join("flipped.parquet");
    let mut refused = 0;
    for at in 0..bytes.len() {
        for mask in [0x01, 0xff] {
            let mut b = bytes.clone();
            b[at] ^= mask;
            std::fs::write(&path, b).unwrap();
            if let Err(e) = Table::read_parquet(&path) {
                assert_named(&path, &e);
                refused += 1;
            }
        }
    }
    assert!(refused > 0, "no flipped file was refused");
}

/// Row groups of 8,192 rows, the last one shorter: cut by the row count alone (so that merged
/// shards write the unsharded table's bytes), not by the parquet crate's defaults (1024 × 1024
/// rows, or a byte size), whatever the table's length.
#[test]
fn rows_go_into_row_groups_of_8192() {
    let rows = 1_100_000u64;
    let table = Table {
        columns: vec![Column::new(RUN, Values::U64((0..rows).map(Some).collect()))],
        meta: BTreeMap::new(),
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.parquet");
    table.write_parquet(&path).unwrap();
    let file = std::fs::File::open(&path).unwrap();
    let reader = parquet::file::reader::SerializedFileReader::new(file).unwrap();
    use parquet::file::reader::FileReader;
    let meta = reader.metadata();
    assert_eq!(meta.num_row_groups(), 135, "⌈1,100,000 / 8,192⌉");
    for (i, g) in meta.row_groups().iter().enumerate() {
        let want = if i < 134 {
            8192
        } else {
            1_100_000 - 134 * 8192
        };
        assert_eq!(g.num_rows(), want, "row group {i}");
    }
    assert_eq!(meta.file_metadata().num_rows(), rows as i64);
    assert_eq!(
        meta.file_metadata().key_value_metadata(),
        None,
        "no ARROW:schema, no meta"
    );
    assert_eq!(Table::read_parquet(&path).unwrap().rows(), rows as usize);
}

/// A Parquet file of other origin: the given arrays, written by the parquet crate directly.
fn foreign_parquet(path: &Path, columns: Vec<(&str, arrow_array::ArrayRef)>) {
    let batch = arrow_array::RecordBatch::try_from_iter(columns).unwrap();
    let file = std::fs::File::create(path).unwrap();
    let mut writer = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None).unwrap();
    writer.write(&batch).unwrap();
    writer.close().unwrap();
}

#[test]
fn parquet_files_of_other_shapes_are_refused() {
    use arrow_array::{ArrayRef, Date32Array, Float64Array, Int64Array, UInt64Array};
    use std::sync::Arc;
    let dir = tempfile::tempdir().unwrap();
    let run: ArrayRef = Arc::new(UInt64Array::from(vec![0, 1]));
    let x: ArrayRef = Arc::new(Float64Array::from(vec![0.5, 1.5]));
    // (file name, its columns, what the refusal must say)
    type Case<'a> = (&'a str, Vec<(&'a str, ArrayRef)>, &'a str);
    let cases: [Case; 4] = [
        (
            "norun.parquet",
            vec![("x", x.clone())],
            "the first column is `x`",
        ),
        (
            "late.parquet",
            vec![("x", x.clone()), ("run", run.clone())],
            "the first column is `x`",
        ),
        (
            "signed.parquet",
            vec![("run", Arc::new(Int64Array::from(vec![0, 1])) as ArrayRef)],
            "column `run` has the Parquet/Arrow type Int64",
        ),
        (
            "date.parquet",
            vec![
                ("run", run),
                ("day", Arc::new(Date32Array::from(vec![1, 2])) as ArrayRef),
            ],
            "column `day` has the Parquet/Arrow type Date32",
        ),
    ];
    for (name, columns, expected) in cases {
        let path = dir.path().join(name);
        foreign_parquet(&path, columns);
        let m = error_text(Table::read_parquet(&path));
        assert!(m.starts_with(&format!("{}: ", path.display())), "{m}");
        assert!(m.contains(expected), "{name}: {m}");
        assert!(m.contains("help: "), "{m}");
    }
}

#[test]
fn tables_breaking_the_invariants_are_not_written() {
    let dir = tempfile::tempdir().unwrap();
    let mut table = sweep_table();
    table.columns.swap(0, 5);
    let path = dir.path().join("swapped.parquet");
    assert!(error_text(table.write_parquet(&path)).contains("the first column is `seed`"));
    assert!(error_text(table.write_csv(&path)).contains("the first column is `seed`"));
    assert!(!path.exists(), "nothing is written");
}

#[test]
fn bad_csv_files_are_errors_with_lines() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &str); 6] = [
        ("empty.csv", "", "no header line"),
        (
            "ragged.csv",
            "run,x\n0,1\n1,2,3\n",
            ":3: this line has 3 fields, the header has 2",
        ),
        ("short.csv", "run,x\n0,1\n1\n", ":3: this line has 1 fields"),
        ("norun.csv", "x,run\n1,0\n", "the first column is `x`"),
        (
            "badrun.csv",
            "run,x\n0,1\nfirst,2\n",
            ":3:1: the `run` field of this line is not a run index",
        ),
        ("order.csv", "run,x\n1,1\n0,2\n", "strictly increasing"),
    ];
    for (name, text, expected) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let m = error_text(Table::read_csv(&path));
        assert!(m.starts_with(&path.display().to_string()), "{m}");
        assert!(m.contains(expected), "{name}: {m}");
    }
    let m = error_text(Table::read_csv(&dir.path().join("absent.csv")));
    assert!(m.starts_with("read ") && m.contains("absent.csv"), "{m}");
}
