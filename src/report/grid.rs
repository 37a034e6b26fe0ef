//! A sweep table's axes, found from its columns alone (a table carries no sweep file): the axis
//! columns sit between `seed` and `error`, and a table is a 2-D grid (a region map) when its two
//! axis columns take n_x and n_y values, rows = n_x · n_y, and row i holds the point
//! (x_{i / n_y}, y_{i mod n_y}) — the order `loopsim sweep` runs a grid in (first axis slowest).

use crate::sweep::table::{Table, Values};

/// The names of the table's axis columns, in order.
pub fn params(table: &Table) -> Vec<String> {
    let names: Vec<&str> = table.columns.iter().map(|c| c.name.as_str()).collect();
    let (Some(seed), Some(error)) = (
        names.iter().position(|n| *n == "seed"),
        names.iter().position(|n| *n == "error"),
    ) else {
        return Vec::new();
    };
    names
        .get(seed + 1..error)
        .unwrap_or_default()
        .iter()
        .map(|s| s.to_string())
        .collect()
}

/// A 2-D grid sweep's two axes: name and increasing values each.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    pub x: (String, Vec<f64>),
    pub y: (String, Vec<f64>),
}

/// The distinct values of `v` in the order they first appear.
fn distinct(v: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for x in v {
        if !out.contains(x) {
            out.push(*x);
        }
    }
    out
}

fn increasing(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[0] < w[1])
}

impl Grid {
    /// The grid of a table that is a whole 2-D grid sweep of numbers (runs 0…n−1, increasing axis
    /// values); None for anything else (a random axis, a shard, a third axis).
    pub fn of(table: &Table) -> Option<Grid> {
        let [xn, yn] = <[String; 2]>::try_from(params(table)).ok()?;
        let col = |name: &str| -> Option<Vec<f64>> {
            match &table.column(name)?.values {
                Values::F64(v) => v.iter().copied().collect(),
                _ => None,
            }
        };
        let (xv, yv) = (col(&xn)?, col(&yn)?);
        let (xs, ys) = (distinct(&xv), distinct(&yv));
        let n = table.rows();
        let runs = table.runs()?;
        let whole = runs.iter().enumerate().all(|(i, r)| *r == i as u64);
        if !whole || n != xs.len() * ys.len() || n < 4 || !increasing(&xs) || !increasing(&ys) {
            return None;
        }
        let ny = ys.len();
        let product = (0..n).all(|i| xv[i] == xs[i / ny] && yv[i] == ys[i % ny]);
        product.then_some(Grid {
            x: (xn, xs),
            y: (yn, ys),
        })
    }

    /// The row of grid point (ix, iy).
    pub fn row(&self, ix: usize, iy: usize) -> usize {
        ix * self.y.1.len() + iy
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::table::Column;

    fn table(x: Vec<f64>, y: Vec<f64>) -> Table {
        let n = x.len() as u64;
        Table {
            columns: vec![
                Column::new("run", Values::U64((0..n).map(Some).collect())),
                Column::new("seed", Values::U64(vec![Some(0); n as usize])),
                Column::new("a", Values::F64(x.into_iter().map(Some).collect())),
                Column::new("b", Values::F64(y.into_iter().map(Some).collect())),
                Column::new("error", Values::Str(vec![None; n as usize])),
            ],
            meta: Default::default(),
        }
    }

    #[test]
    fn a_product_in_run_order_is_a_grid_and_random_draws_are_not() {
        let g = Grid::of(&table(
            vec![1.0, 1.0, 1.0, 2.0, 2.0, 2.0],
            vec![0.0, 5.0, 9.0, 0.0, 5.0, 9.0],
        ));
        let g = g.expect("a 2 × 3 grid");
        assert_eq!(g.x, ("a".to_string(), vec![1.0, 2.0]));
        assert_eq!(g.y.1, vec![0.0, 5.0, 9.0]);
        assert_eq!(g.row(1, 2), 5);
        // Two random axes: every value distinct, no product.
        assert_eq!(
            Grid::of(&table(vec![0.3, 0.1, 0.7, 0.2], vec![0.9, 0.4, 0.5, 0.6])),
            None
        );
    }
}
