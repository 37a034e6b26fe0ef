//! The page of a sweep, from its table (`loopsim sweep`'s .parquet or .csv): the summary (runs,
//! errors, failures with their Wilson 95 % interval, the column statistics), the first rows, a
//! region map per plant when the sweep is a 2-D grid, and histograms of settling times, final
//! values and peak inputs otherwise (a Monte Carlo sweep above all).

use std::path::Path;

use super::grid::Grid;
use super::html::Page;
use super::plot::{self, Cell, Sample};
use super::run::color;
use super::Built;
use crate::plant::PlantKind;
use crate::sweep::table::{stats_text, wilson_95, Table, Values};

/// Rows the page's table shows (the file holds them all).
pub const TABLE_ROWS: usize = 30;

/// The page of the sweep table `table` read from `path`.
pub fn page(path: &Path, table: &Table) -> crate::error::Result<Built> {
    let name = table
        .meta
        .get("loopsim.sweep.name")
        .cloned()
        .unwrap_or_else(|| {
            path.file_stem()
                .map_or("sweep".into(), |s| s.to_string_lossy().into_owned())
        });
    let mut page = Page::new(&format!("Sweep report: {name}"));
    page.paragraph(&format!("Table {}.", path.display()));
    let plants = plants(table);
    summary(&mut page, table, &plants);
    rows(&mut page, path, table);
    let plots = match Grid::of(table) {
        Some(grid) => region_maps(&mut page, table, &grid, &plants)?,
        None => histograms(&mut page, table, &plants)?,
    };
    Ok(Built {
        html: page.render(),
        plots,
    })
}

/// The plants the table measured (those with a `{plant}.converged` column).
pub fn plants(table: &Table) -> Vec<PlantKind> {
    [PlantKind::Physics, PlantKind::Analytic]
        .into_iter()
        .filter(|p| table.column(&format!("{}.converged", p.name())).is_some())
        .collect()
}

fn bools(table: &Table, name: &str) -> Vec<Option<bool>> {
    match table.column(name).map(|c| &c.values) {
        Some(Values::Bool(v)) => v.clone(),
        _ => Vec::new(),
    }
}

/// The f64 values of a column (None where missing or not a number column).
pub fn numbers(table: &Table, name: &str) -> Vec<Option<f64>> {
    match table.column(name).map(|c| &c.values) {
        Some(Values::F64(v)) => v.clone(),
        _ => Vec::new(),
    }
}

/// `k of n: p % (95 % CI lo–hi %, Wilson)` over the rows that have a value, as `loopsim sweep`
/// prints it.
pub fn rate(values: &[Option<bool>]) -> String {
    let n = values.iter().filter(|v| v.is_some()).count();
    let k = values.iter().filter(|v| **v == Some(true)).count();
    if n == 0 {
        return "no run measured it".into();
    }
    let (p, lo, hi) = wilson_95(k, n);
    format!(
        "{k} of {n}: {:.1} % (95 % CI {:.1}–{:.1} %, Wilson)",
        100.0 * p,
        100.0 * lo,
        100.0 * hi
    )
}

fn summary(page: &mut Page, table: &Table, plants: &[PlantKind]) {
    page.heading("Summary");
    let runs = table.rows();
    let mut rows = vec![vec![
        "runs".to_string(),
        match table.meta.get("loopsim.sweep.runs") {
            Some(all) => format!("{runs} of {all}"),
            None => runs.to_string(),
        },
    ]];
    let errors = match table.column("error").map(|c| &c.values) {
        Some(Values::Str(v)) => v.iter().filter(|e| e.is_some()).count(),
        _ => 0,
    };
    rows.push(vec!["could not run".into(), errors.to_string()]);
    rows.push(vec!["failed".into(), rate(&bools(table, "failed"))]);
    for p in plants {
        let not: Vec<Option<bool>> = bools(table, &format!("{}.converged", p.name()))
            .iter()
            .map(|c| c.map(|c| !c))
            .collect();
        rows.push(vec![format!("{} did not converge", p.name()), rate(&not)]);
    }
    page.table(&["runs".into(), "count".into()], &rows);
    page.note("Column statistics (as `loopsim sweep` prints them):");
    page.pre(&stats_text(table, &["run", "seed"]));
}

/// Whether the page's table shows column `name`: the run, its values and outcome, convergence
/// and settling (the final values, peaks and differences are in the statistics and the file).
fn shown(table: &Table, name: &str) -> bool {
    let params = super::grid::params(table);
    name == "run"
        || name == "error"
        || name == "failed"
        || params.iter().any(|p| p == name)
        || name.ends_with(".converged")
        || name.contains(".settling_s.")
        || name == "expect.passed"
}

fn rows(page: &mut Page, path: &Path, table: &Table) {
    let columns: Vec<_> = table
        .columns
        .iter()
        .filter(|c| shown(table, &c.name))
        .collect();
    let n = table.rows().min(TABLE_ROWS);
    page.heading("Runs");
    page.note(&format!(
        "The first {n} of {} rows, {} of the {} columns; {} holds them all.",
        table.rows(),
        columns.len(),
        table.columns.len(),
        path.display()
    ));
    let header: Vec<String> = columns.iter().map(|c| c.name.clone()).collect();
    let body: Vec<Vec<String>> = (0..n)
        .map(|i| columns.iter().map(|c| cell(&c.values, i)).collect())
        .collect();
    page.table(&header, &body);
}

/// Row `i` of a column as text (empty when missing).
fn cell(values: &Values, i: usize) -> String {
    match values {
        Values::U64(v) => v[i].map_or(String::new(), |x| x.to_string()),
        Values::F64(v) => v[i].map_or(String::new(), plot::format_value),
        Values::Bool(v) => v[i].map_or(String::new(), |x| x.to_string()),
        Values::Str(v) => v[i].clone().unwrap_or_default(),
    }
}

/// One region map per plant; returns how many.
fn region_maps(
    page: &mut Page,
    table: &Table,
    grid: &Grid,
    plants: &[PlantKind],
) -> crate::error::Result<usize> {
    page.heading("Region maps");
    page.note(&format!(
        "One cell per run: {} across, {} up; converged means every [sweep.converged] state stayed in its band over the run's last second.",
        grid.x.0, grid.y.0
    ));
    let errors: Vec<bool> = match table.column("error").map(|c| &c.values) {
        Some(Values::Str(v)) => v.iter().map(Option::is_some).collect(),
        _ => vec![false; table.rows()],
    };
    let mut svgs = Vec::new();
    for p in plants {
        let conv = bools(table, &format!("{}.converged", p.name()));
        let cell = |ix: usize, iy: usize| {
            let i = grid.row(ix, iy);
            match (errors[i], conv.get(i).copied().flatten()) {
                (true, _) => Cell::Error,
                (_, Some(true)) => Cell::Converged,
                _ => Cell::NotConverged,
            }
        };
        let title = format!("converged, {} plant", p.name());
        svgs.push(plot::heatmap(
            &title,
            (&grid.x.0, &grid.x.1),
            (&grid.y.0, &grid.y.1),
            &cell,
        )?);
    }
    page.plots(&svgs);
    Ok(svgs.len())
}

/// The measured quantities a histogram shows, as (column suffix after `{plant}.`, title):
/// settling times, final values, peak inputs — those the table has.
pub fn histogram_quantities(table: &Table, plants: &[PlantKind]) -> Vec<String> {
    let Some(first) = plants.first() else {
        return Vec::new();
    };
    let prefix = format!("{}.", first.name());
    table
        .columns
        .iter()
        .filter_map(|c| c.name.strip_prefix(&prefix))
        .filter(|q| {
            q.starts_with("settling_s.") || q.starts_with("final.") || q.starts_with("peak_input.")
        })
        .map(str::to_string)
        .filter(|q| {
            plants.iter().any(|p| {
                numbers(table, &format!("{}.{q}", p.name()))
                    .iter()
                    .flatten()
                    .any(|v| v.is_finite())
            })
        })
        .collect()
}

/// One histogram per measured quantity, the plants overlaid; returns how many.
fn histograms(page: &mut Page, table: &Table, plants: &[PlantKind]) -> crate::error::Result<usize> {
    page.heading("Distributions over the runs");
    page.note("Settling times (last time |state| is outside its [sweep.converged] band), final values and peak |applied input|, one histogram each, the plants overlaid; runs without the value (diverged, could not run) are left out.");
    let mut svgs = Vec::new();
    for q in histogram_quantities(table, plants) {
        let columns: Vec<Vec<f64>> = plants
            .iter()
            .map(|p| {
                numbers(table, &format!("{}.{q}", p.name()))
                    .into_iter()
                    .flatten()
                    .collect()
            })
            .collect();
        let samples: Vec<Sample> = plants
            .iter()
            .zip(&columns)
            .map(|(p, v)| Sample {
                label: p.name().into(),
                color: color(*p),
                values: v,
            })
            .collect();
        svgs.push(plot::histogram(&q, &axis_label(&q), &samples)?);
    }
    page.plots(&svgs);
    Ok(svgs.len())
}

/// The x label of a quantity's histogram (settling times in s; other units are the model's).
fn axis_label(q: &str) -> String {
    match q.strip_prefix("settling_s.") {
        Some(state) => format!("settling time of {state} [s]"),
        None => q.to_string(),
    }
}
