//! PLACEHOLDER until the table module lands.
use std::collections::BTreeMap;
#[derive(Clone, Debug, PartialEq)]
pub enum Values { U64(Vec<Option<u64>>), F64(Vec<Option<f64>>), Bool(Vec<Option<bool>>), Str(Vec<Option<String>>) }
#[derive(Clone, Debug, PartialEq)]
pub struct Column { pub name: String, pub values: Values }
#[derive(Clone, Debug, PartialEq)]
pub struct Table { pub columns: Vec<Column>, pub meta: BTreeMap<String, String> }

impl Table {
    pub fn rows(&self) -> usize { self.columns.first().map_or(0, |c| match &c.values { Values::U64(v) => v.len(), _ => 0 }) }
    pub fn column(&self, name: &str) -> Option<&Column> { self.columns.iter().find(|c| c.name == name) }
    pub fn write_parquet(&self, _p: &std::path::Path) -> crate::error::Result<()> { Ok(()) }
    pub fn write_csv(&self, _p: &std::path::Path) -> crate::error::Result<()> { Ok(()) }
    pub fn read_parquet(_p: &std::path::Path) -> crate::error::Result<Table> { todo!() }
    pub fn read_csv(_p: &std::path::Path) -> crate::error::Result<Table> { todo!() }
    pub fn merge(_t: Vec<(std::path::PathBuf, Table)>) -> crate::error::Result<Table> { todo!() }
}
pub fn stats_text(_t: &Table, _skip: &[&str]) -> String { String::new() }
pub fn wilson_95(k: usize, n: usize) -> (f64, f64, f64) { (k as f64 / n as f64, 0.0, 1.0) }
