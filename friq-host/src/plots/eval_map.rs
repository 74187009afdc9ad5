//! `friq eval --plot`: steps per start as a heat map over two state dimensions (a cell per start
//! of a grid, a dot per start otherwise; timeouts black), or a histogram of steps for another
//! number of dimensions.

use super::{check_extension, err, png, register_font, COLORS};
use crate::error::HostError;
use crate::eval::EvalRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// What the plot shows: the runs, the state names and box, the step limit, and, for a grid, its
/// counts per dimension (the cells' size).
pub struct EvalPlot<'a> {
    /// Title.
    pub title: &'a str,
    /// The runs.
    pub rows: &'a [EvalRow],
    /// State names.
    pub names: &'a [String],
    /// `(low, high)` per state dimension.
    pub state_box: &'a [(f64, f64)],
    /// Steps per run at most.
    pub max_steps: u32,
    /// A grid's counts, if the starts are one.
    pub grid: Option<&'a [usize]>,
}

/// Steps to a colour from blue (fast) through yellow to red (slow); timeouts black.
fn colour(steps: u32, success: bool, lo: f64, hi: f64) -> RGBColor {
    if !success {
        return BLACK;
    }
    let t = ((f64::from(steps) - lo) / (hi - lo).max(1.0)).clamp(0.0, 1.0);
    let mix = |a: u8, b: u8, u: f64| (f64::from(a) + (f64::from(b) - f64::from(a)) * u) as u8;
    let (a, b, u) = if t < 0.5 {
        ((49, 54, 149), (255, 255, 191), t * 2.0)
    } else {
        ((255, 255, 191), (165, 0, 38), t * 2.0 - 1.0)
    };
    RGBColor(mix(a.0, b.0, u), mix(a.1, b.1, u), mix(a.2, b.2, u))
}

fn heat<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &EvalPlot<'_>) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (bx, by) = (p.state_box[0], p.state_box[1]);
    let half = |(lo, hi): (f64, f64), n: usize| (hi - lo) / (2.0 * (n.max(2) - 1) as f64);
    let (hx, hy) = match p.grid {
        Some(g) => (half(bx, g[0]), half(by, g[1])),
        None => (0.0, 0.0),
    };
    let succeeded = p
        .rows
        .iter()
        .filter(|r| r.success)
        .map(|r| f64::from(r.steps));
    let (lo, hi) = succeeded.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
        (l.min(s), h.max(s))
    });
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "{}: steps per start, {lo:.0} (blue) to {hi:.0} (red), timeout black",
                p.title
            ),
            ("sans-serif", 16),
        )
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d((bx.0 - hx)..(bx.1 + hx), (by.0 - hy)..(by.1 + hy))
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(p.names[0].as_str())
        .y_desc(p.names[1].as_str())
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    let cells = p.rows.iter().map(|r| {
        let (x, y) = (r.start[0], r.start[1]);
        let c = colour(r.steps, r.success, lo, hi);
        if p.grid.is_some() {
            Rectangle::new([(x - hx, y - hy), (x + hx, y + hy)], c.filled()).into_dyn()
        } else {
            Circle::new((x, y), 4, c.filled()).into_dyn()
        }
    });
    chart.draw_series(cells).map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

fn histogram<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    p: &EvalPlot<'_>,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let bins = 50u32;
    let width = p.max_steps.div_ceil(bins).max(1);
    let mut counts = vec![0u32; bins as usize + 1];
    for r in p.rows {
        counts[(r.steps / width).min(bins) as usize] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(1).max(1);
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{}: steps per start", p.title), ("sans-serif", 16))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(52)
        .build_cartesian_2d(0u32..(bins + 1) * width, 0u32..top + top / 10 + 1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("steps")
        .y_desc("starts")
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(counts.iter().enumerate().map(|(i, &c)| {
            let x = i as u32 * width;
            Rectangle::new([(x, 0), (x + width, c)], COLORS[1].filled())
        }))
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &EvalPlot<'_>) -> Result<(), String> {
    if p.names.len() == 2 && p.state_box.len() == 2 && p.grid.is_none_or(|g| g.len() == 2) {
        heat(root, p)
    } else {
        histogram(root, p)
    }
}

/// The evaluation's plot, as SVG or PNG by the file's extension.
///
/// # Errors
/// [`HostError::Io`] if drawing or writing fails.
pub fn eval_map(path: &Path, plot: &EvalPlot<'_>) -> Result<(), HostError> {
    by_extension!(path, (900, 700), draw, plot)
}
