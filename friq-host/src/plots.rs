//! friq's plots (SVG and PNG with plotters): the study's learning curves per case and its η
//! sweep, and a run's episode curve.

use crate::error::HostError;
use crate::study::stats::quantile;
use crate::study::survival::KaplanMeier;
use crate::study::{observations, select, steps_at, RunResult, Study, PAPER_TABLE_4};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in and known to be valid; a failure would only lose the text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const COLORS: [RGBColor; 5] = [
    RGBColor(90, 90, 90),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(214, 39, 40),
];

fn err(path: &Path, e: impl std::fmt::Display) -> HostError {
    HostError::Io {
        path: path.display().to_string(),
        message: format!("drawing failed: {e}"),
    }
}

/// Per-episode median and quartiles of steps over the runs of a configuration.
pub fn curve(runs: &[&RunResult], episodes: usize) -> Vec<(f64, f64, f64, f64)> {
    (1..=episodes)
        .map(|e| {
            let mut v: Vec<f64> = runs.iter().filter_map(|r| steps_at(r, e)).collect();
            v.sort_by(f64::total_cmp);
            (
                e as f64,
                quantile(&v, 0.25),
                quantile(&v, 0.5),
                quantile(&v, 0.75),
            )
        })
        .collect()
}

fn learning<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    study: &Study,
    results: &[RunResult],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let configs: Vec<(&str, Vec<&RunResult>)> = study
        .table
        .iter()
        .filter_map(|&c| {
            let name = study.cases.get(c)?.name.as_str();
            Some((name, select(results, c, study.table_eta(c))))
        })
        .collect();
    // The baseline drawn in every other panel: the case without expert rules, if there is one.
    let baseline = study
        .table
        .iter()
        .position(|&c| study.table_eta(c).is_none());
    let longest = configs
        .iter()
        .flat_map(|(_, rs)| {
            rs.iter()
                .map(|r| r.convergence.unwrap_or(r.episodes) as usize)
        })
        .max()
        .unwrap_or(1)
        .clamp(2, 300);
    let root = root
        .titled(
            "Learning curves: median steps per episode, interquartile band (grey dashes: no expert rules)",
            ("sans-serif", 20),
        )
        .map_err(|e| e.to_string())?;
    let panels = root.split_evenly((configs.len().div_ceil(3).max(1), 3));
    let empty = baseline
        .and_then(|b| configs.get(b))
        .map(|(_, runs)| curve(runs, longest));
    for (i, ((case, runs), panel)) in configs.iter().zip(panels.iter()).enumerate() {
        let color = COLORS[i % COLORS.len()];
        let c = curve(runs, longest);
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!(
                    "{} ({} runs, {} censored)",
                    case,
                    runs.len(),
                    runs.iter().filter(|r| r.convergence.is_none()).count()
                ),
                ("sans-serif", 16),
            )
            .margin(8)
            .x_label_area_size(34)
            .y_label_area_size(44)
            .build_cartesian_2d(1f64..longest as f64, 0f64..1050f64)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_desc("episode")
            .y_desc("steps")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.0}"))
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| e.to_string())?;
        let mut band: Vec<(f64, f64)> = c.iter().map(|&(e, lo, _, _)| (e, lo)).collect();
        band.extend(c.iter().rev().map(|&(e, _, _, hi)| (e, hi)));
        chart
            .draw_series(std::iter::once(Polygon::new(
                band,
                color.mix(0.25).filled(),
            )))
            .map_err(|e| e.to_string())?;
        if let Some(empty) = empty.as_ref().filter(|_| Some(i) != baseline) {
            chart
                .draw_series(DashedLineSeries::new(
                    empty.iter().map(|&(e, _, m, _)| (e, m)),
                    4,
                    4,
                    COLORS[0].mix(0.7).stroke_width(1),
                ))
                .map_err(|e| e.to_string())?;
        }
        chart
            .draw_series(LineSeries::new(
                c.iter().map(|&(e, _, m, _)| (e, m)),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Kaplan–Meier quartiles (25 %, median, 75 %) of the episodes to an event (`f`) over `runs`,
/// censored runs included; `f64::INFINITY` for a quartile not reached (more runs censored).
pub fn km_quartiles(runs: &[&RunResult], f: impl Fn(&RunResult) -> Option<u32>) -> (f64, f64, f64) {
    let km = KaplanMeier::new(&observations(runs, f));
    let q = |p| km.quantile(p).unwrap_or(f64::INFINITY);
    (q(0.25), q(0.5), q(0.75))
}

/// The legend of the study's sweep: upper left, on a light background.
fn upper_left_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    font_size: u32,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", font_size))
        .draw()
        .map_err(|e| e.to_string())
}

/// The paper's Table 4 convergence at `eta`, if it has that η.
fn paper_at(eta: f64) -> Option<f64> {
    PAPER_TABLE_4.iter().find(|p| p.0 == eta).map(|p| p.1)
}

fn sweep<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (study, case): (&Study, usize),
    results: &[RunResult],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut points = Vec::new();
    let mut ymax: f64 = 40.0;
    for &eta in &study.config.etas {
        let paper = paper_at(eta);
        let runs = select(results, case, Some(eta));
        let q = km_quartiles(&runs, |r| r.convergence);
        for v in [q.0, q.1, q.2] {
            if v.is_finite() {
                ymax = ymax.max(v * 1.1);
            }
        }
        points.push((eta, paper, q));
    }
    // A quartile not reached (too many runs censored) draws its bar to the top.
    let mut points: Vec<_> = points
        .into_iter()
        .map(|(eta, paper, (lo, m, hi))| (eta, paper, (lo, m, hi.min(ymax))))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut chart = ChartBuilder::on(root)
        .caption(
            "η sweep: episodes to convergence (proper rules; paper's Figure 2)",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d((0.0001f64..1.5f64).log_scale(), 0f64..ymax)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc("η (log scale)")
        .y_desc("episodes")
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    let ours = COLORS[1];
    let theirs = COLORS[4];
    let first = COLORS[2];
    let firsts: Vec<(f64, f64)> = study
        .config
        .etas
        .iter()
        .filter_map(|&eta| {
            let m = km_quartiles(&select(results, case, Some(eta)), |r| r.first_success).1;
            m.is_finite().then_some((eta, m))
        })
        .collect();
    let mut firsts = firsts;
    firsts.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(DashedLineSeries::new(firsts, 6, 4, first.stroke_width(2)))
        .map_err(|e| e.to_string())?
        .label("friq: median first success (Kaplan–Meier)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], first.stroke_width(2)));
    chart
        .draw_series(
            points
                .iter()
                .filter(|p| p.2 .0.is_finite())
                .map(|&(eta, _, (lo, _, hi))| {
                    PathElement::new(vec![(eta, lo), (eta, hi)], ours.stroke_width(2))
                }),
        )
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(LineSeries::new(
            points
                .iter()
                .filter(|p| p.2 .1.is_finite())
                .map(|&(eta, _, (_, m, _))| (eta, m)),
            ours.stroke_width(2),
        ))
        .map_err(|e| e.to_string())?
        .label("friq: median convergence, quartiles (Kaplan–Meier, censored runs included)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], ours.stroke_width(2)));
    chart
        .draw_series(
            points
                .iter()
                .filter_map(|&(eta, p, _)| Some(Circle::new((eta, p?), 5, theirs.filled()))),
        )
        .map_err(|e| e.to_string())?
        .label("paper, Table 4")
        .legend(move |(x, y)| Circle::new((x + 9, y), 5, theirs.filled()));
    upper_left_legend(&mut chart, 14)?;
    root.present().map_err(|e| e.to_string())
}

/// Draws `$draw(&root, args…)` in memory as SVG or PNG, by `$path`'s extension, and writes the
/// file through [`crate::output::write`] (whole or not at all: plotters' own file writing
/// replaces the file in place and loses the last write's error in a dropped buffer).
macro_rules! by_extension {
    ($path:expr, $size:expr, $draw:ident, $($arg:expr),*) => {{
        register_font();
        let path: &Path = $path;
        check_extension(path)?;
        let bytes = match path.extension().and_then(|e| e.to_str()) {
            Some("svg") => {
                let mut text = String::new();
                let drawn =
                    $draw(&SVGBackend::with_string(&mut text, $size).into_drawing_area(), $($arg),*);
                drawn.map(|()| text.into_bytes())
            }
            Some("png") => {
                let (w, h): (u32, u32) = $size;
                let mut rgb = vec![0u8; w as usize * h as usize * 3];
                let drawn =
                    $draw(&BitMapBackend::with_buffer(&mut rgb, $size).into_drawing_area(), $($arg),*);
                drawn.and_then(|()| png(&rgb, $size))
            }
            // `check_extension` let only the two through.
            _ => Err("not an .svg or .png name".to_string()),
        }
        .map_err(|e| err(path, e))?;
        crate::output::write(path, &bytes)
    }};
}

/// `rgb` (as [`BitMapBackend`] draws it) as a PNG file's bytes, encoded as plotters' own file
/// output encodes it.
fn png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    Ok(bytes)
}

pub mod eval_map;
pub use eval_map::eval_map;

const SIZE: (u32, u32) = (1100, 680);

/// A plot's file name ends in `.svg` or `.png` (what [`episode_curve`] can draw); checked
/// before a run, so that a wrong name is refused before the training.
///
/// # Errors
/// [`HostError::Usage`] naming the path otherwise.
pub fn check_extension(path: &Path) -> Result<(), HostError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg" | "png") => Ok(()),
        _ => Err(HostError::Usage(format!(
            "{}: the plot's file name must end in .svg or .png",
            path.display()
        ))),
    }
}

/// Writes `learning_curves.{svg,png}` (if the study has Table 11 cases) and
/// `eta_sweep.{svg,png}` (if it has a sweep) into `dir`.
///
/// # Errors
/// [`HostError::Io`] naming the file that could not be drawn or written.
pub fn write_all(dir: &Path, study: &Study, results: &[RunResult]) -> Result<(), HostError> {
    for ext in ["svg", "png"] {
        if !study.table.is_empty() {
            let path = dir.join(format!("learning_curves.{ext}"));
            by_extension!(&path, SIZE, learning, study, results)?;
        }
        if let Some(case) = study.sweep {
            let path = dir.join(format!("eta_sweep.{ext}"));
            by_extension!(&path, SIZE, sweep, (study, case), results)?;
        }
    }
    Ok(())
}

fn episode_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    rows: &[crate::train::EpisodeRow],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let n = rows.len().max(2) as f64;
    let (lo, hi) = rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), r| {
            (l.min(r.total_reward), h.max(r.total_reward))
        });
    let pad = ((hi - lo).abs() * 0.05).max(1.0);
    let max_rules = rows.iter().map(|r| r.rules).max().unwrap_or(1) as f64 * 1.05;
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .right_y_label_area_size(52)
        .build_cartesian_2d(1f64..n, (lo - pad)..(hi + pad))
        .map_err(|e| e.to_string())?
        .set_secondary_coord(1f64..n, 0f64..max_rules);
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc("episode")
        .y_desc("total reward")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .configure_secondary_axes()
        .y_desc("rules")
        .y_label_formatter(&|y| format!("{y:.0}"))
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(LineSeries::new(
            rows.iter().map(|r| (f64::from(r.episode), r.total_reward)),
            COLORS[1].stroke_width(2),
        ))
        .map_err(|e| e.to_string())?
        .label("total reward")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], COLORS[1].stroke_width(2)));
    chart
        .draw_secondary_series(LineSeries::new(
            rows.iter().map(|r| (f64::from(r.episode), r.rules as f64)),
            COLORS[3].stroke_width(2),
        ))
        .map_err(|e| e.to_string())?
        .label("rules (right axis)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], COLORS[3].stroke_width(2)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// The learning curve of one run (total reward and rules per episode), as SVG or PNG by the
/// file's extension.
///
/// # Errors
/// [`HostError::Usage`] for another extension, [`HostError::Io`] if drawing or writing fails.
pub fn episode_curve(
    path: &Path,
    title: &str,
    rows: &[crate::train::EpisodeRow],
) -> Result<(), HostError> {
    by_extension!(path, (900, 420), episode_chart, title, rows)
}
