//! The study's figures (PNG and SVG): every metric against `N`, and the trade-off of the
//! exchange policies against `N`.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::measure::Point;
use super::policy::PolicyRow;
use super::tables::{medians, METRICS};
use crate::campaign::figures::Res;

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// `scale.png`: every metric against `N` in log-log, a line per transport and policy.
pub fn grid_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, points: &[Point]) -> Res
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let med = medians(points);
    let panels = root.split_evenly((4, 4));
    for (i, (panel, m)) in panels.iter().zip(METRICS).enumerate() {
        let series: Vec<(String, Vec<(f64, f64)>)> = med
            .iter()
            .map(|((t, pol), by_n)| {
                let pts = by_n
                    .iter()
                    .filter_map(|(n, v)| v[i].filter(|y| *y > 0.0).map(|y| (*n as f64, y)))
                    .collect();
                (format!("{t} {pol}"), pts)
            })
            .collect();
        let all: Vec<&(f64, f64)> = series.iter().flat_map(|(_, p)| p).collect();
        if all.is_empty() {
            continue;
        }
        let (x0, x1) = all.iter().fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.0), a.1.max(p.0)));
        let (y0, y1) = all.iter().fold((f64::MAX, f64::MIN), |a, p| (a.0.min(p.1), a.1.max(p.1)));
        let mut chart = ChartBuilder::on(panel)
            .caption(m.label, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(52)
            .build_cartesian_2d((x0 * 0.8..x1 * 1.25).log_scale(), (y0 * 0.7..y1 * 1.4).log_scale())?;
        chart.configure_mesh().x_desc("N").x_labels(6).y_labels(6).draw()?;
        for (k, (name, pts)) in series.iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
                .label(name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], c.stroke_width(2)));
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
        }
        if i == 0 {
            chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
        }
    }
    root.present()?;
    Ok(())
}

/// A line per policy of `get` against `N` in chart `c`.
fn draw_policies<DB: DrawingBackend, Y: Ranged<ValueType = f64>>(
    c: &mut ChartContext<'_, DB, Cartesian2d<LogCoord<f64>, Y>>,
    rows: &[PolicyRow],
    policies: &[String],
    get: fn(&PolicyRow) -> Option<f64>,
) -> Res
where
    DB::ErrorType: 'static,
{
    for (k, p) in policies.iter().enumerate() {
        let col = COLOURS[k % COLOURS.len()];
        let pts: Vec<(f64, f64)> =
            rows.iter().filter(|r| &r.policy == p).filter_map(|r| get(r).map(|y| (r.n as f64, y))).collect();
        c.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))?
            .label(p.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2)));
        c.draw_series(pts.iter().map(|&q| Circle::new(q, 3, col.filled())))?;
    }
    Ok(())
}

/// `trade-off.png`: deltas, false detections, resources and load of each policy against `N`.
pub fn trade_off_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, rows: &[PolicyRow]) -> Res
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 4));
    type Get = fn(&PolicyRow) -> Option<f64>;
    let specs: [(&str, Get, bool); 4] = [
        ("median delta at detection (motor solid, sensor dashed)", |r| r.motor_delta_median, false),
        ("false detections / robot-hour (fault-free)", |r| Some(r.false_per_robot_hour), false),
        ("median resources per robot, T_P", |r| r.median_resources_tp, false),
        ("bytes handed / robot / tick", |r| Some(r.delivered_bytes_per_tick_per_robot), true),
    ];
    let mut policies: Vec<String> = rows.iter().map(|r| r.policy.clone()).collect();
    policies.dedup();
    for (panel, (title, get, log)) in panels.iter().zip(specs) {
        let ns: Vec<f64> = rows.iter().map(|r| r.n as f64).collect();
        let (x0, x1) = ns.iter().fold((f64::MAX, f64::MIN), |a, &n| (a.0.min(n), a.1.max(n)));
        let ys: Vec<f64> =
            rows.iter().filter_map(get).chain(rows.iter().filter_map(|r| r.sensor_delta_median)).collect();
        let y1 = ys.iter().fold(0.0f64, |a, &b| a.max(b)).max(1e-3) * 1.2;
        let mut b = ChartBuilder::on(panel);
        b.caption(title, ("sans-serif", 14)).margin(8).x_label_area_size(28).y_label_area_size(52);
        let x = (x0 * 0.8..x1 * 1.25).log_scale();
        if log {
            let y0 = rows.iter().filter_map(get).fold(f64::MAX, f64::min).max(1.0) * 0.5;
            let mut c = b.build_cartesian_2d(x, (y0..y1 * 2.0).log_scale())?;
            c.configure_mesh().x_desc("N").y_labels(5).draw()?;
            draw_policies(&mut c, rows, &policies, get)?;
            c.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
        } else {
            let mut c = b.build_cartesian_2d(x, 0.0..y1)?;
            c.configure_mesh().x_desc("N").draw()?;
            draw_policies(&mut c, rows, &policies, get)?;
            if title.starts_with("median delta") {
                for (k, p) in policies.iter().enumerate() {
                    let col = COLOURS[k % COLOURS.len()];
                    let pts: Vec<(f64, f64)> = rows
                        .iter()
                        .filter(|r| &r.policy == p)
                        .filter_map(|r| r.sensor_delta_median.map(|y| (r.n as f64, y)))
                        .collect();
                    c.draw_series(DashedLineSeries::new(pts, 6, 4, col.stroke_width(2)))?;
                }
            }
        }
    }
    root.present()?;
    Ok(())
}
