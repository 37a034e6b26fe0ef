//! The Parquet form of a sweep table: U64 → UInt64, F64 → Float64, Bool → Boolean, Str → Utf8,
//! all nullable; row groups of 8,192 rows; uncompressed; the table's meta as the file's key-value metadata.
//!
//! No embedded Arrow schema is written (`ARROW:schema`): the Parquet logical types already give
//! these four Arrow types back, and the file's key-value metadata then holds the meta alone.

use std::fs::File;
use std::panic::AssertUnwindSafe;
use std::path::Path;
use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::UInt64Array;
use arrow_array::{Array, ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::arrow_writer::{ArrowWriter, ArrowWriterOptions};
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{WriterProperties, WriterVersion};

use super::{Column, Table, Values};
use crate::error::{Error, Location, Result};

/// What to try when a file is not a loopsim Parquet table.
const HELP: &str = "give a .parquet file written by `loopsim sweep` (or rerun the sweep to \
                    write it again)";

/// Writes `table` to `path` (see the module doc); the same table always gives the same bytes.
pub(super) fn write(table: &Table, path: &Path) -> Result<()> {
    table.check(path)?;
    let file = std::fs::File::create(path).map_err(|e| Error::io("write", path, e))?;
    let out = std::io::BufWriter::new(file);
    let written = encode(table, out).map_err(|e| match e {
        parquet::errors::ParquetError::External(io) => Error::Io {
            action: "write",
            path: path.to_path_buf(),
            source: std::io::Error::other(io),
            help: None,
        },
        e => Error::input(
            Location::file(path),
            format!("could not encode the table as Parquet: {e}"),
            "this is a bug in loopsim; please report it with the sweep file",
        ),
    })?;
    written
        .into_inner()
        .map_err(|e| Error::io("write", path, e.into_error()))?;
    Ok(())
}

/// `table` as Parquet, written to `out` (the same table always gives the same bytes).
fn encode<W: std::io::Write + Send>(
    table: &Table,
    out: W,
) -> std::result::Result<W, parquet::errors::ParquetError> {
    let fields: Vec<Field> = table
        .columns
        .iter()
        .map(|c| Field::new(c.name.clone(), data_type(&c.values), true))
        .collect();
    let schema = Arc::new(Schema::new(fields));
    let options = ArrowWriterOptions::new()
        .with_properties(properties(table))
        .with_skip_arrow_metadata(true);
    let mut writer = ArrowWriter::try_new_with_options(out, schema.clone(), options)?;
    // One row group at a time, built from its slice of the columns: the writer holds one group's
    // arrays and pages, not a copy of the whole table.
    let rows = table.rows();
    for start in (0..rows.max(1)).step_by(ROW_GROUP_ROWS) {
        let range = start..(start + ROW_GROUP_ROWS).min(rows);
        let arrays: Vec<ArrayRef> = table
            .columns
            .iter()
            .map(|c| array(&c.values, range.clone()))
            .collect();
        writer.write(&RecordBatch::try_new(schema.clone(), arrays)?)?;
        writer.flush()?;
    }
    writer.into_inner()
}

/// Rows per Parquet row group. The groups depend on the row count alone, so a table merged from
/// shards still writes the bytes of the unsharded one.
const ROW_GROUP_ROWS: usize = 8192;

/// Fixed writer settings: row groups of [`ROW_GROUP_ROWS`] rows (cut by `encode`), no
/// compression, the meta sorted by key (a BTreeMap's order).
fn properties(table: &Table) -> WriterProperties {
    let meta: Vec<KeyValue> = table
        .meta
        .iter()
        .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
        .collect();
    WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_1_0)
        .set_compression(Compression::UNCOMPRESSED)
        .set_max_row_group_row_count(None)
        .set_max_row_group_bytes(None)
        .set_key_value_metadata((!meta.is_empty()).then_some(meta))
        .build()
}

/// The Arrow type of a column.
fn data_type(values: &Values) -> DataType {
    match values {
        Values::U64(_) => DataType::UInt64,
        Values::F64(_) => DataType::Float64,
        Values::Bool(_) => DataType::Boolean,
        Values::Str(_) => DataType::Utf8,
    }
}

/// The Arrow array of rows `range` of a column (f64 bits kept: NaN payloads, -0.0).
fn array(values: &Values, range: std::ops::Range<usize>) -> ArrayRef {
    match values {
        Values::U64(v) => Arc::new(UInt64Array::from(v[range].to_vec())),
        Values::F64(v) => Arc::new(Float64Array::from(v[range].to_vec())),
        Values::Bool(v) => Arc::new(BooleanArray::from(v[range].to_vec())),
        Values::Str(v) => Arc::new(StringArray::from(v[range].to_vec())),
    }
}

/// Reads the table at `path` (see the module doc) and checks it.
///
/// The parquet crate (58.4.2) panics on some corrupt files (a flipped byte in a page's
/// definition levels: "offset + len out of bounds" in arrow-buffer); such a panic is caught and
/// becomes an input error here. The panic's message still reaches stderr through the panic hook.
pub(super) fn read(path: &Path) -> Result<Table> {
    let file = File::open(path).map_err(|e| Error::io("open", path, e))?;
    let bad = |message: String| Error::input(Location::file(path), message, HELP);
    let table = match std::panic::catch_unwind(AssertUnwindSafe(|| decode(file))) {
        Ok(decoded) => decoded.map_err(bad)?,
        Err(panic) => {
            let why = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            return Err(bad(format!(
                "the Parquet data is corrupt (the parquet reader failed: {why})"
            )));
        }
    };
    table.check(path)?;
    Ok(table)
}

/// The table in `file`, or what is wrong with it.
fn decode(file: File) -> std::result::Result<Table, String> {
    let builder = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| format!("not a Parquet file: {e}"))?;
    let meta = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .into_iter()
        .flatten()
        .map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default()))
        .collect();
    let mut columns = empty_columns(builder.schema())?;
    let reader = builder
        .build()
        .map_err(|e| format!("cannot read the Parquet file: {e}"))?;
    for batch in reader {
        let batch = batch.map_err(|e| format!("cannot read the Parquet data: {e}"))?;
        for (column, array) in columns.iter_mut().zip(batch.columns()) {
            append(&mut column.values, array.as_ref());
        }
    }
    Ok(Table { columns, meta })
}

/// One empty column per field of `schema`, or what is wrong with a field's type.
fn empty_columns(schema: &Schema) -> std::result::Result<Vec<Column>, String> {
    schema
        .fields()
        .iter()
        .map(|f| {
            let values = match f.data_type() {
                DataType::UInt64 => Values::U64(Vec::new()),
                DataType::Float64 => Values::F64(Vec::new()),
                DataType::Boolean => Values::Bool(Vec::new()),
                DataType::Utf8 => Values::Str(Vec::new()),
                other => {
                    return Err(format!(
                        "column `{}` has the Parquet/Arrow type {other}; a loopsim table holds \
                         only UInt64, Float64, Boolean and Utf8 columns",
                        f.name()
                    ))
                }
            };
            Ok(Column::new(f.name().clone(), values))
        })
        .collect()
}

/// Appends `array` (of the type `empty_columns` chose for `values`) to `values`.
fn append(values: &mut Values, array: &dyn Array) {
    match values {
        Values::U64(v) => v.extend(array.as_primitive::<UInt64Type>().iter()),
        Values::F64(v) => v.extend(array.as_primitive::<Float64Type>().iter()),
        Values::Bool(v) => v.extend(array.as_boolean().iter()),
        Values::Str(v) => v.extend(array.as_string::<i32>().iter().map(|s| s.map(String::from))),
    }
}
