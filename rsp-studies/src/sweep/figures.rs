//! The sweep's figures: the stability rate per controller, the CDF of max |e_x| per
//! controller, and the robustness map.

use std::path::Path;

use plotters::prelude::*;

use super::spec::Sweep;
use super::summary::{MapSummary, Summary};
use crate::Error;
use crate::plot::{self as common, Panel, Series};
use rsp_experiment::output::Staged;
use rsp_experiment::scenario::ControllerKind;

type Drawn = Result<(), Box<dyn std::error::Error>>;

fn color_of(name: &str) -> RGBColor {
    ControllerKind::from_name(name).map_or(BLACK, common::controller_color)
}

/// Draws every figure into `figures/` of `staged`; returns their file names.
pub fn draw_all(staged: &mut Staged, sweep: &Sweep, s: &Summary) -> Result<Vec<String>, Error> {
    let mut names = Vec::new();
    let mut one = |name: &str, draw: &dyn Fn(&Path) -> Drawn| -> Result<(), Error> {
        let path = staged.file(format!("figures/{name}"))?;
        draw(&path).map_err(|e| Error::Figure {
            path: path.clone(),
            message: e.to_string(),
        })?;
        names.push(name.to_owned());
        Ok(())
    };
    one("stability.png", &|p| stability(p, s))?;
    one("max-error-cdf.png", &|p| cdf(p, s))?;
    if let Some(map) = &s.map {
        one("robustness-map.png", &|p| {
            robustness_map(p, &sweep.name, map)
        })?;
    }
    Ok(names)
}

/// One bar per controller: the share of its runs that reached their end.
fn stability(path: &Path, s: &Summary) -> Drawn {
    common::register_font();
    common::png(path, (900, 420), |root| {
        root.fill(&WHITE)?;
        let n = s.controllers.len().max(1);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{}: stability rate per controller ({} samples)",
                    s.name, s.samples
                ),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n as f64, 0.0..105.0)?;
        let names: Vec<&str> = s.controllers.iter().map(|c| c.controller).collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE)
            .x_labels(n * 2 + 1)
            .x_label_formatter(&|x| {
                let i = x.floor() as usize;
                if (x - i as f64 - 0.5).abs() < 0.01 {
                    names.get(i).map_or_else(String::new, |n| (*n).to_owned())
                } else {
                    String::new()
                }
            })
            .y_desc("runs that completed [%]")
            .label_style(("sans-serif", 14))
            .draw()?;
        for (i, c) in s.controllers.iter().enumerate() {
            let rate = 100.0 * c.stability_rate;
            let x = i as f64;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x + 0.2, 0.0), (x + 0.8, rate)],
                color_of(c.controller).filled(),
            )))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("{rate:.1} %"),
                (x + 0.35, (rate + 2.0).min(103.0)),
                ("sans-serif", 14),
            )))?;
        }
        root.present()?;
        Ok(())
    })
}

/// The fraction of all runs with max |e_x| at most x, per controller: it levels off at the
/// stability rate (a failed run never counts).
fn cdf(path: &Path, s: &Summary) -> Drawn {
    let series = s
        .controllers
        .iter()
        .map(|c| {
            let n = c.runs.max(1) as f64;
            let points: Vec<(f64, f64)> = c
                .sorted_max_err_deg
                .iter()
                .enumerate()
                .map(|(i, e)| (*e, (i + 1) as f64 / n))
                .collect();
            Series {
                label: format!(
                    "{} ({:.1} % stable)",
                    c.controller,
                    100.0 * c.stability_rate
                ),
                points: common::thin(points, 2000),
                color: color_of(c.controller),
            }
        })
        .collect();
    common::draw(
        path,
        &format!("{}: distribution of max |e_x|", s.name),
        &[Panel {
            title: "share of all runs with max |e_x| at most x".into(),
            x_label: "max |e_x| [deg]".into(),
            y_label: "share of runs".into(),
            series,
        }],
    )
}

/// Per controller, the mean max |e_x| of the stable runs in each cell (colour, a shared
/// logarithmic scale) and the share of failed runs (the number in the cell, when any).
fn robustness_map(path: &Path, name: &str, map: &MapSummary) -> Drawn {
    common::register_font();
    let panels = map.cells.len().max(1);
    let width = 460 * panels as u32 + 130;
    common::png(path, (width, 520), |root| {
        root.fill(&WHITE)?;
        let root = root.titled(
            &format!("{name}: mean max |e_x| of the stable runs per cell (number: % failed)"),
            ("sans-serif", 20),
        )?;
        let errors = map
            .cells
            .iter()
            .flat_map(|(_, rows)| rows.iter().flatten())
            .filter_map(|c| c.mean_max_err_deg)
            .filter(|e| *e > 0.0);
        let (lo, hi) = errors.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), e| {
            (a.min(e), b.max(e))
        });
        let (lo, hi) = if lo < hi {
            (lo.ln(), hi.ln())
        } else {
            (0.0, 1.0)
        };
        let (x0, x1) = map.x_range;
        let (y0, y1) = map.y_range;
        let (dx, dy) = ((x1 - x0) / map.bins as f64, (y1 - y0) / map.bins as f64);
        let (maps, scale) = root.split_horizontally(width - 130);
        color_bar(&scale, lo, hi)?;
        for (area, (controller, rows)) in maps.split_evenly((1, panels)).iter().zip(&map.cells) {
            let mut chart = ChartBuilder::on(area)
                .caption(*controller, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(x0..x1.max(x0 + 1e-12), y0..y1.max(y0 + 1e-12))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(map.x)
                .y_desc(map.y)
                .label_style(("sans-serif", 12))
                .draw()?;
            for (iy, row) in rows.iter().enumerate() {
                for (ix, cell) in row.iter().enumerate() {
                    if cell.runs == 0 {
                        continue;
                    }
                    let (cx, cy) = (x0 + dx * ix as f64, y0 + dy * iy as f64);
                    let fill = cell.mean_max_err_deg.map_or(RGBColor(40, 40, 40), |e| {
                        let t = ((e.max(1e-300).ln() - lo) / (hi - lo)).clamp(0.0, 1.0);
                        heat(t)
                    });
                    chart.draw_series(std::iter::once(Rectangle::new(
                        [(cx, cy), (cx + dx, cy + dy)],
                        fill.filled(),
                    )))?;
                    if cell.unstable > 0 {
                        let share = 100.0 * cell.unstable as f64 / cell.runs as f64;
                        chart.draw_series(std::iter::once(Text::new(
                            format!("{share:.0}"),
                            (cx + 0.2 * dx, cy + 0.6 * dy),
                            ("sans-serif", 11).into_font().color(&WHITE),
                        )))?;
                    }
                }
            }
        }
        root.present()?;
        Ok(())
    })
}

/// The colour scale of the map: `ln(max |e_x| [deg])` from `lo` to `hi`, labelled in
/// degrees; dark grey is a cell with no stable run.
fn color_bar(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    lo: f64,
    hi: f64,
) -> Drawn {
    let mut chart = ChartBuilder::on(area)
        .caption("[deg]", ("sans-serif", 14))
        .margin_top(40)
        .margin_bottom(50)
        .margin_right(10)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&|v| format!("{:.3}", v.exp()))
        .label_style(("sans-serif", 12))
        .draw()?;
    let steps = 100;
    let step = (hi - lo) / steps as f64;
    chart.draw_series((0..steps).map(|i| {
        let v = lo + step * i as f64;
        Rectangle::new(
            [(0.0, v), (1.0, v + step)],
            heat(i as f64 / steps as f64).filled(),
        )
    }))?;
    Ok(())
}

/// A perceptually ordered colour scale from dark blue (0) through teal and green to
/// yellow (1), after matplotlib's viridis.
fn heat(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let lerp = |p: f64, q: f64| (p + (q - p) * f).round().clamp(0.0, 255.0) as u8;
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}
