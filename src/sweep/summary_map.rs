//! The region map of a 2-D grid sweep: per plant, one character per cell — `#` converged, `.`
//! not (diverged or outside its band), `E` could not run — the first axis across, the second
//! up, with the axes' ends labelled.

use std::fmt::Write as _;

use super::table::{Table, Values};
use super::Sweep;

/// The map, if the sweep is a 2-D grid of all its runs (a shard's table has gaps: none).
pub fn text(sweep: &Sweep, table: &Table) -> Option<String> {
    let (xs, ys) = sweep.points.map_axes()?;
    if table.rows() != xs.len() * ys.len() {
        return None;
    }
    let errors = match &table.column("error")?.values {
        Values::Str(v) => v.clone(),
        _ => return None,
    };
    let (xk, yk) = (&sweep.points.axes[0].key, &sweep.points.axes[1].key);
    let mut s = String::new();
    for p in &sweep.schema.plants {
        let Values::Bool(conv) = &table.column(&format!("{}.converged", p.name()))?.values else {
            return None;
        };
        let _ = writeln!(
            s,
            "region map, {}: # converged, . not, E no run ({xk} across, {yk} up)",
            p.name()
        );
        for iy in (0..ys.len()).rev() {
            let label = if iy + 1 == ys.len() || iy == 0 {
                ys[iy].to_string()
            } else {
                String::new()
            };
            let _ = write!(s, "{label:>10} ");
            for ix in 0..xs.len() {
                // Run index: the first axis varies slowest.
                let i = ix * ys.len() + iy;
                let c = match (&errors[i], conv[i]) {
                    (Some(_), _) => 'E',
                    (_, Some(true)) => '#',
                    _ => '.',
                };
                s.push(c);
            }
            s.push('\n');
        }
        let (first, last) = (xs[0].to_string(), xs[xs.len() - 1].to_string());
        let pad = xs.len().saturating_sub(first.len() + last.len()).max(1);
        let _ = writeln!(s, "{:>10} {first}{}{last}", "", " ".repeat(pad));
    }
    Some(s)
}
