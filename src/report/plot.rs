//! The plots of a report, drawn by plotters into SVG strings: time plots, a heatmap, histograms
//! and paired bars. Text stays SVG `<text>` in the browser's sans-serif font (plotters without
//! its `ttf` feature reads no font file and only estimates text widths).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub use plotters::style::RGBColor;

use crate::error::{Error, Result};

/// The physics plant's colour, in the recordings' 3-D scene and in every plot.
pub const PHYSICS: RGBColor = RGBColor(70, 130, 220);
/// The analytic model's colour.
pub const ANALYTIC: RGBColor = RGBColor(240, 150, 40);
/// Limits and other reference lines.
pub const LIMIT: RGBColor = RGBColor(200, 40, 40);
/// The difference physics − analytic.
pub const DIFF: RGBColor = RGBColor(90, 90, 90);

/// Width and height of one plot, px (two side by side fill the page's 1200 px).
pub const SIZE: (u32, u32) = (590, 300);

/// Samples kept per drawn series: a longer series is reduced to the min and max of each of
/// `MAX_POINTS / 2` buckets, so that peaks stay and the page stays small.
const MAX_POINTS: usize = 1200;

/// One named line of a time plot.
pub struct Line<'a> {
    pub label: String,
    pub color: RGBColor,
    /// Stroke width, px (the physics line is drawn wider than the analytic one over it, so
    /// that both show where they coincide).
    pub width: u32,
    pub t_s: &'a [f64],
    pub values: &'a [f64],
}

/// A horizontal reference line (an actuator limit).
pub struct Level {
    pub label: String,
    pub value: f64,
}

/// A plotting failure (plotters writing into a String: no I/O can fail, only bad geometry).
fn failed(what: &str, e: impl std::fmt::Display) -> Error {
    Error::design(
        format!("cannot draw the plot `{what}`: {e}"),
        "report this as a bug of `loopsim report`, with the input file",
    )
}

/// The legend every plot shares: top right, on white of opacity `background`, thin border.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    background: f64,
    title: &str,
) -> Result<()> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 12))
        .background_style(WHITE.mix(background))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(|e| failed(title, e))
}

/// Runs `draw` on a fresh SVG canvas of [`SIZE`] and returns the SVG markup.
fn svg(
    what: &str,
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
) -> Result<String> {
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| failed(what, e))?;
        draw(&root)?;
        root.present().map_err(|e| failed(what, e))?;
    }
    Ok(out)
}

/// The range of the finite values, widened by 5 % (and to ±1 around a constant).
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return (-1.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1.0) * 0.1
    };
    (lo - pad, hi + pad)
}

/// The points of a series, reduced to the min and max of each bucket when it is long.
pub fn decimate(t_s: &[f64], values: &[f64]) -> Vec<(f64, f64)> {
    let n = t_s.len().min(values.len());
    if n <= MAX_POINTS {
        return t_s
            .iter()
            .copied()
            .zip(values.iter().copied())
            .take(n)
            .collect();
    }
    let buckets = MAX_POINTS / 2;
    let mut out = Vec::with_capacity(MAX_POINTS);
    for b in 0..buckets {
        let (start, end) = (
            b * n / buckets,
            ((b + 1) * n / buckets).max(b * n / buckets + 1),
        );
        let slice = start..end.min(n);
        let lo = slice
            .clone()
            .min_by(|&i, &j| values[i].total_cmp(&values[j]));
        let hi = slice.max_by(|&i, &j| values[i].total_cmp(&values[j]));
        if let (Some(lo), Some(hi)) = (lo, hi) {
            for i in if lo <= hi { [lo, hi] } else { [hi, lo] } {
                out.push((t_s[i], values[i]));
            }
        }
    }
    out
}

/// A time plot: the lines over t, the levels as thin horizontal lines, a legend naming each.
pub fn time_plot(title: &str, y_label: &str, lines: &[Line], levels: &[Level]) -> Result<String> {
    let series: Vec<Vec<(f64, f64)>> = lines.iter().map(|l| decimate(l.t_s, l.values)).collect();
    let (t0, t1) = series
        .iter()
        .flatten()
        .map(|p| p.0)
        .filter(|t| t.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
            (a.min(t), b.max(t))
        });
    let (t0, t1) = if t0 < t1 { (t0, t1) } else { (0.0, 1.0) };
    let (y0, y1) = span(
        series
            .iter()
            .flatten()
            .map(|p| p.1)
            .chain(levels.iter().map(|l| l.value)),
    );
    svg(title, |root| {
        let e = |e| failed(title, e);
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(y_label)
            .max_light_lines(1)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
        for (line, points) in lines.iter().zip(series) {
            let style = line.color.stroke_width(line.width);
            chart
                .draw_series(LineSeries::new(points, style))
                .map_err(e)?
                .label(line.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
        for level in levels {
            let drawn = chart
                .draw_series(LineSeries::new(
                    [(t0, level.value), (t1, level.value)],
                    LIMIT.stroke_width(1),
                ))
                .map_err(e)?;
            if !level.label.is_empty() {
                drawn.label(level.label.as_str()).legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], LIMIT.stroke_width(1))
                });
            }
        }
        draw_legend(&mut chart, 0.8, title)
    })
}

/// What one cell of a region map shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cell {
    Converged,
    NotConverged,
    /// The run could not run.
    Error,
}

impl Cell {
    fn color(self) -> RGBColor {
        match self {
            Cell::Converged => RGBColor(60, 160, 90),
            Cell::NotConverged => RGBColor(225, 225, 225),
            Cell::Error => RGBColor(200, 40, 40),
        }
    }
}

/// The cell edges around increasing cell centres `v`: midway between neighbours, and half a
/// step beyond the ends (a single value gets ±0.5).
fn edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let (first, last) = if n > 1 {
        (v[1] - v[0], v[n - 1] - v[n - 2])
    } else {
        (1.0, 1.0)
    };
    let mut out = vec![v[0] - first / 2.0];
    out.extend(v.windows(2).map(|w| (w[0] + w[1]) / 2.0));
    out.push(v[n - 1] + last / 2.0);
    out
}

/// A region map: one coloured rectangle per grid point (`cell(ix, iy)`), centred on its values.
pub fn heatmap(
    title: &str,
    (x_label, xs): (&str, &[f64]),
    (y_label, ys): (&str, &[f64]),
    cell: &dyn Fn(usize, usize) -> Cell,
) -> Result<String> {
    if xs.is_empty() || ys.is_empty() {
        return Err(failed(title, "an axis without values"));
    }
    let (ex, ey) = (edges(xs), edges(ys));
    svg(title, |root| {
        let e = |e| failed(title, e);
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(ex[0]..ex[xs.len()], ey[0]..ey[ys.len()])
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
        let rects = (0..xs.len()).flat_map(|ix| {
            let (ex, ey) = (&ex, &ey);
            (0..ys.len()).map(move |iy| {
                Rectangle::new(
                    [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])],
                    cell(ix, iy).color().filled(),
                )
            })
        });
        chart.draw_series(rects).map_err(e)?;
        for (label, c) in [
            ("converged", Cell::Converged),
            ("not converged", Cell::NotConverged),
            ("could not run", Cell::Error),
        ] {
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(e)?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], c.color().filled())
                });
        }
        draw_legend(&mut chart, 0.85, title)
    })
}

/// One sample of values of a histogram, drawn in its colour.
pub struct Sample<'a> {
    pub label: String,
    pub color: RGBColor,
    pub values: &'a [f64],
}

/// Bins of a histogram of n values: √n, at least 5 and at most 30.
fn bin_count(n: usize) -> usize {
    ((n as f64).sqrt().ceil() as usize).clamp(5, 30)
}

/// A histogram of the finite values of each sample, on shared bins, the samples overlaid
/// half-transparent.
pub fn histogram(title: &str, x_label: &str, samples: &[Sample]) -> Result<String> {
    let finite =
        |s: &Sample| -> Vec<f64> { s.values.iter().copied().filter(|v| v.is_finite()).collect() };
    let all: Vec<f64> = samples.iter().flat_map(finite).collect();
    let (lo, hi) = span(all.iter().copied());
    let bins = bin_count(samples.iter().map(|s| finite(s).len()).max().unwrap_or(0));
    let width = (hi - lo) / bins as f64;
    let counts: Vec<Vec<usize>> = samples
        .iter()
        .map(|s| {
            let mut c = vec![0; bins];
            for v in finite(s) {
                c[(((v - lo) / width) as usize).min(bins - 1)] += 1;
            }
            c
        })
        .collect();
    let top = counts.iter().flatten().copied().max().unwrap_or(0).max(1) as f64 * 1.15;
    svg(title, |root| {
        let e = |e| failed(title, e);
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(36)
            .y_label_area_size(50)
            .build_cartesian_2d(lo..hi, 0.0..top)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc("runs")
            .max_light_lines(1)
            .y_label_formatter(&|n| format!("{n:.0}"))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(e)?;
        for (s, c) in samples.iter().zip(&counts) {
            let color = s.color;
            let bars = c.iter().enumerate().filter(|(_, n)| **n > 0).map(|(b, n)| {
                let x = lo + b as f64 * width;
                Rectangle::new([(x, 0.0), (x + width, *n as f64)], color.mix(0.55).filled())
            });
            chart
                .draw_series(bars)
                .map_err(e)?
                .label(format!("{} ({} runs)", s.label, finite(s).len()))
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], color.mix(0.55).filled())
                });
        }
        draw_legend(&mut chart, 0.85, title)
    })
}

/// The paper's bar colour.
pub const PAPER: RGBColor = RGBColor(120, 120, 120);
/// The sandbox's bar colour.
pub const SANDBOX: RGBColor = RGBColor(60, 160, 90);

/// Two bars, the paper's value and the sandbox's, each with its number written above it.
pub fn paired_bars(title: &str, unit: &str, paper: f64, sandbox: f64) -> Result<String> {
    let (lo, hi) = span([0.0, paper, sandbox].into_iter());
    let (lo, hi) = (lo.min(0.0), hi + 0.1 * (hi - lo));
    let bars = [("paper", paper, PAPER), ("sandbox", sandbox, SANDBOX)];
    svg(title, |root| {
        let e = |e| failed(title, e);
        let mut chart = ChartBuilder::on(root)
            .caption(title, ("sans-serif", 15))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(64)
            .build_cartesian_2d((0..1).into_segmented(), lo..hi)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .max_light_lines(1)
            .x_label_formatter(&|x| match x {
                SegmentValue::CenterOf(i) => bars.get(*i as usize).map_or("", |b| b.0).to_string(),
                _ => String::new(),
            })
            .y_desc(unit)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(e)?;
        for (i, (_, value, color)) in (0..).zip(bars) {
            let (from, to) = (SegmentValue::Exact(i), SegmentValue::Exact(i + 1));
            let mut bar = Rectangle::new([(from, 0.0), (to, value)], color.filled());
            bar.set_margin(0, 0, 30, 30);
            chart.draw_series([bar]).map_err(e)?;
            let style = TextStyle::from(("sans-serif", 13).into_font())
                .pos(Pos::new(HPos::Center, VPos::Bottom));
            let at = (SegmentValue::CenterOf(i), value.max(0.0) + 0.02 * (hi - lo));
            chart
                .draw_series([Text::new(format_value(value), at, style)])
                .map_err(e)?;
        }
        Ok(())
    })
}

/// A number as a bar's label: 4 significant digits.
pub fn format_value(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:.3e}")
    } else {
        let digits = (3 - v.abs().log10().floor().max(-3.0) as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    }
}
