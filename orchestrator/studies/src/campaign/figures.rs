//! The paper's figures, drawn with plotters as PNG and SVG.
//!
//! - `d0-sweep`: median resources per robot against d0 for every setup, T_P* filled and
//!   T_R* open (Fig PFDDRAnalysis);
//! - `aapd-deltas`: box plots of the deltas of AAPD's motor and sensor detections, with the
//!   paper's medians marked (Fig AAPD_Dets);
//! - `aapd-compare`: T_P, T_R and the best T_R* per setup (Fig AAPDAnalysis);
//! - `aapd-sizes` (beyond the paper): AAPD's median deltas and fault-free false
//!   detections against N, one line per suppression variant.

use std::error::Error;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use swarm_orchestrator::files::Staged;
use swarm_protocol::scenario::{Algorithm, ArenaKind, Suppression};

use super::aggregate::{Aggregate, SizesCell};
use super::experiments::{Setup, SIZES};
use super::paper;
use super::stats::median_f64;
use crate::files::FileError;

/// What a drawing function returns: plotters' errors differ per backend.
pub(crate) type Res = Result<(), Box<dyn Error>>;

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Plotters failed (often: no font found through fontconfig; install one, e.g. DejaVu).
    #[error("cannot draw {}: {message}", path.display())]
    Draw {
        /// The figure's file.
        path: std::path::PathBuf,
        /// Plotters' reason.
        message: String,
    },
    /// The figures folder could not be made.
    #[error(transparent)]
    File(#[from] FileError),
}

const FONT: &str = "sans-serif";
const TP_COLOUR: RGBColor = RGBColor(31, 119, 180);
const STAR_COLOUR: RGBColor = RGBColor(150, 150, 150);

fn ymax(values: impl Iterator<Item = f64>) -> f64 {
    (values.fold(0.0f64, f64::max) * 1.15).max(1.0).ceil()
}

fn sweep<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, agg: &Aggregate) -> Res
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled("Median resources per robot against d0: T_P* filled, T_R* open", (FONT, 24))?;
    let setups = Setup::all();
    let top = ymax(agg.sweep.iter().filter_map(|p| p.median));
    for (i, area) in root.split_evenly((3, 4)).iter().enumerate() {
        let (row, col) = (i / 4, i % 4);
        let si = col * 3 + row;
        let mut chart = ChartBuilder::on(area)
            .caption(setups[si].label(), (FONT, 16))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(36)
            .build_cartesian_2d(0.0f64..1.0f64, 0.0f64..top)?;
        chart.configure_mesh().disable_x_mesh().x_labels(10).y_labels(6).x_desc("d0").draw()?;
        let w = 0.035;
        let pts = |pred: bool| agg.sweep.iter().filter(move |p| p.setup == si && p.predictive == pred);
        chart
            .draw_series(pts(true).filter_map(|p| {
                p.median.map(|m| Rectangle::new([(p.d0 - w, 0.0), (p.d0, m)], TP_COLOUR.filled()))
            }))?
            .label("T_P*")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], TP_COLOUR.filled()));
        chart
            .draw_series(pts(false).filter_map(|p| {
                p.median.map(|m| Rectangle::new([(p.d0, 0.0), (p.d0 + w, m)], BLACK.stroke_width(1)))
            }))?
            .label("T_R*")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], BLACK.stroke_width(1)));
        if i == 0 {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE)
                .border_style(BLACK)
                .draw()?;
        }
    }
    root.present()?;
    Ok(())
}

fn deltas<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, agg: &Aggregate) -> Res
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let Some(d) = &agg.deltas else { return Ok(()) };
    let mut chart = ChartBuilder::on(&root)
        .caption("delta at AAPD's detections, N = 10, GPF, open (red: the paper's median)", (FONT, 18))
        .margin(12)
        .x_label_area_size(32)
        .y_label_area_size(44)
        .build_cartesian_2d(0.0f64..3.0f64, 0.0f32..1.0f32)?;
    let names = ["", "motor", "sensor", ""];
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(4)
        .x_label_formatter(&|x| names.get(x.round() as usize).map_or(String::new(), |s| s.to_string()))
        .y_desc("delta")
        .draw()?;
    for (x, values, paper_median) in
        [(1.0, &d.motor, paper::MEDIAN_DELTA_MOTOR), (2.0, &d.sensor, paper::MEDIAN_DELTA_SENSOR)]
    {
        if !values.is_empty() {
            let q = Quartiles::new(values);
            chart.draw_series(std::iter::once(Boxplot::new_vertical(x, &q).width(60).style(TP_COLOUR)))?;
        }
        let y = paper_median as f32;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x - 0.3, y), (x + 0.3, y)],
            RED.stroke_width(2),
        )))?;
    }
    root.present()?;
    Ok(())
}

fn compare<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, agg: &Aggregate) -> Res
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let setups = Setup::all();
    let top = ymax(agg.aapd.iter().flat_map(|a| [a.tp, a.tr, a.best_tr_star.map(|b| b.0)]).flatten());
    let mut chart = ChartBuilder::on(&root)
        .caption("Median resources per robot with AAPD: T_P, T_R and the best T_R*", (FONT, 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(44)
        .build_cartesian_2d(-0.5f64..11.5f64, 0.0f64..top)?;
    let labels: Vec<String> = setups.iter().map(Setup::label).collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(12)
        .x_label_formatter(&|x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                labels.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .y_desc("median resources per robot")
        .draw()?;
    let bar = |i: usize, k: f64, v: f64| {
        [(i as f64 - 0.4 + k * 0.27, 0.0), (i as f64 - 0.4 + (k + 1.0) * 0.27 - 0.02, v)]
    };
    let rows = || agg.aapd.iter();
    chart
        .draw_series(
            rows().filter_map(|a| a.tp.map(|v| Rectangle::new(bar(a.setup, 0.0, v), TP_COLOUR.filled()))),
        )?
        .label("T_P")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], TP_COLOUR.filled()));
    chart
        .draw_series(
            rows().filter_map(|a| a.tr.map(|v| Rectangle::new(bar(a.setup, 1.0, v), BLACK.stroke_width(1)))),
        )?
        .label("T_R")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], BLACK.stroke_width(1)));
    chart
        .draw_series(rows().filter_map(|a| {
            a.best_tr_star.map(|b| Rectangle::new(bar(a.setup, 2.0, b.0), STAR_COLOUR.filled()))
        }))?
        .label("best T_R*")
        .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], STAR_COLOUR.filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE)
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn variant_colour(v: Suppression) -> RGBColor {
    match v {
        Suppression::Sum => RGBColor(214, 39, 40),
        Suppression::Swarm => RGBColor(44, 160, 44),
        Suppression::Heard => TP_COLOUR,
    }
}

fn sizes<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, agg: &Aggregate) -> Res
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(
        "AAPD against swarm size (global exchange): median delta, motor solid and sensor dashed (top); fault-free detections per 10 robot-hours (bottom)",
        (FONT, 18),
    )?;
    let columns = [
        (Algorithm::Gpf, ArenaKind::Open),
        (Algorithm::Lpf, ArenaKind::Open),
        (Algorithm::Gpf, ArenaKind::Constrained),
        (Algorithm::Lpf, ArenaKind::Constrained),
    ];
    // False detections span 0 to hundreds: drawn as log10(1 + f), labelled as f.
    let top_false =
        squash(agg.sizes.iter().filter_map(|c| c.false_per_10_robot_hours()).fold(10.0, f64::max)).ceil();
    for (i, area) in root.split_evenly((2, 4)).iter().enumerate() {
        let (row, col) = (i / 4, i % 4);
        sizes_panel(area, agg, columns[col], row, top_false, i == 0)?;
    }
    root.present()?;
    Ok(())
}

/// A false-detection rate as the bottom row of `aapd-sizes` plots it: `log10(1 + f)`.
fn squash(f: f64) -> f64 {
    (1.0 + f).log10()
}

/// The global-exchange cells of `aapd-sizes` for variant `v` and one algorithm and arena.
fn sizes_cells(
    agg: &Aggregate,
    v: Suppression,
    (a, arena): (Algorithm, ArenaKind),
) -> impl Iterator<Item = &SizesCell> {
    agg.sizes.iter().filter(move |c| {
        c.suppression == v && c.local_range.is_none() && c.setup.algorithm == a && c.setup.arena == arena
    })
}

/// The x of swarm size `n`: its index in [`SIZES`], so the sizes are evenly spaced.
fn x_of(n: u32) -> f64 {
    SIZES.iter().position(|&s| s == n).unwrap_or(0) as f64
}

/// One panel of `aapd-sizes`: median deltas (`row` 0) or false detections (`row` 1) of
/// one algorithm and arena against N, a line per suppression variant.
fn sizes_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    agg: &Aggregate,
    setup: (Algorithm, ArenaKind),
    row: usize,
    top_false: f64,
    legend: bool,
) -> Res
where
    DB::ErrorType: 'static,
{
    let title = format!("{} {}", setup.0.paper_name(), setup.1.name());
    let y_top = if row == 0 { 1.0 } else { top_false };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 16))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(52)
        .build_cartesian_2d(-0.2f64..(SIZES.len() as f64 - 0.8), 0.0f64..y_top)?;
    let unsquash = |y: &f64| {
        if row == 0 {
            format!("{y:.1}")
        } else {
            format!("{}", (10f64.powf(*y) - 1.0).round())
        }
    };
    chart
        .configure_mesh()
        .x_labels(SIZES.len())
        .x_label_formatter(&|x| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 {
                SIZES.get(k as usize).map_or(String::new(), |n| format!("N={n}"))
            } else {
                String::new()
            }
        })
        .y_labels(if row == 0 { 11 } else { 2 * top_false as usize + 1 })
        .y_label_formatter(&unsquash)
        .y_desc(if row == 0 { "median delta" } else { "false / 10 robot-hours (log)" })
        .draw()?;
    for v in Suppression::ALL {
        sizes_series(&mut chart, agg, setup, row, v)?;
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE)
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

/// The line of variant `v` in a panel of `aapd-sizes`: motor solid and sensor dashed in
/// the top row, false detections in the bottom one.
fn sizes_series<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    agg: &Aggregate,
    setup: (Algorithm, ArenaKind),
    row: usize,
    v: Suppression,
) -> Res
where
    DB::ErrorType: 'static,
{
    let colour = variant_colour(v);
    if row == 0 {
        for (motor, style) in [(true, colour.stroke_width(2)), (false, colour.stroke_width(1))] {
            let pts: Vec<(f64, f64)> = sizes_cells(agg, v, setup)
                .filter_map(|c| {
                    median_f64(if motor { &c.motor } else { &c.sensor }).map(|m| (x_of(c.setup.robots), m))
                })
                .collect();
            if motor {
                chart.draw_series(LineSeries::new(pts.clone(), style))?.label(v.name()).legend(
                    move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], colour.stroke_width(2)),
                );
            } else {
                chart.draw_series(DashedLineSeries::new(pts.clone(), 6, 4, style))?;
            }
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
        }
    } else {
        let pts: Vec<(f64, f64)> = sizes_cells(agg, v, setup)
            .filter_map(|c| c.false_per_10_robot_hours().map(|f| (x_of(c.setup.robots), squash(f))))
            .collect();
        chart.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))?;
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }
    Ok(())
}

/// Draws one figure as `<stem>.png` and `<stem>.svg` in `dir`.
pub(crate) fn both(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    draw_png: impl Fn(DrawingArea<BitMapBackend, Shift>) -> Res,
    draw_svg: impl Fn(DrawingArea<SVGBackend, Shift>) -> Res,
) -> Result<(), FigureError> {
    // plotters opens a path itself: it gets a fresh temporary one beside the figure,
    // renamed onto the figure once drawn (see swarm_orchestrator::files)
    let png = dir.join(format!("{stem}.png"));
    let staged = Staged::new(&png).map_err(FileError::from)?;
    draw_png(BitMapBackend::new(staged.path(), size).into_drawing_area())
        .map_err(|e| FigureError::Draw { path: png.clone(), message: e.to_string() })?;
    staged.commit().map_err(FileError::from)?;
    let svg = dir.join(format!("{stem}.svg"));
    let staged = Staged::new(&svg).map_err(FileError::from)?;
    draw_svg(SVGBackend::new(staged.path(), size).into_drawing_area())
        .map_err(|e| FigureError::Draw { path: svg.clone(), message: e.to_string() })?;
    staged.commit().map_err(FileError::from)?;
    Ok(())
}

/// Draws every figure the aggregate has data for into `dir`; returns their stems.
pub fn draw_all(dir: &Path, agg: &Aggregate) -> Result<Vec<&'static str>, FigureError> {
    std::fs::create_dir_all(dir).map_err(FileError::on("create", dir))?;
    let mut made = Vec::new();
    if agg.sweep.iter().any(|p| p.predictive) {
        both(dir, "d0-sweep", (1600, 1000), |a| sweep(a, agg), |a| sweep(a, agg))?;
        made.push("d0-sweep");
    }
    if agg.deltas.is_some() {
        both(dir, "aapd-deltas", (700, 600), |a| deltas(a, agg), |a| deltas(a, agg))?;
        made.push("aapd-deltas");
    }
    if !agg.aapd.is_empty() {
        both(dir, "aapd-compare", (1600, 600), |a| compare(a, agg), |a| compare(a, agg))?;
        made.push("aapd-compare");
    }
    if !agg.sizes.is_empty() {
        both(dir, "aapd-sizes", (1600, 900), |a| sizes(a, agg), |a| sizes(a, agg))?;
        made.push("aapd-sizes");
    }
    Ok(made)
}
