//! Figures as PNG: panels of curves stacked in one image, drawn with plotters into an RGB
//! buffer and the shipped DejaVu Sans (no system font library), then encoded with `png`.
//! The reproduction's and the sweep's figures both draw with it.

use std::error::Error;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use rsp_experiment::scenario::ControllerKind;

/// One curve: a label, points `(t, y)` and a colour.
pub struct Series {
    /// Legend text.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Its colour.
    pub color: RGBColor,
}

/// One panel of a figure.
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// X-axis label (with units).
    pub x_label: String,
    /// Y-axis label (with units).
    pub y_label: String,
    /// Curves.
    pub series: Vec<Series>,
}

/// The time axis' label.
pub const TIME: &str = "t [s]";

/// A fixed colour per controller, the same in every figure.
pub fn controller_color(kind: ControllerKind) -> RGBColor {
    match kind {
        ControllerKind::Stbc => RGBColor(200, 30, 30),
        ControllerKind::Ctc => RGBColor(30, 90, 200),
        ControllerKind::Smc => RGBColor(40, 150, 60),
        ControllerKind::SmcTde => RGBColor(150, 80, 170),
        ControllerKind::StbcElementwise => RGBColor(120, 120, 120),
        ControllerKind::StbcIntegral => RGBColor(150, 90, 40),
        ControllerKind::StbcLpm => RGBColor(230, 140, 20),
        ControllerKind::StbcRlpm => RGBColor(200, 30, 30),
        ControllerKind::CtcRlpm => RGBColor(30, 90, 200),
    }
}

/// Colours of joints / axes 1, 2, 3.
pub const AXIS_COLORS: [RGBColor; 3] = [
    RGBColor(200, 30, 30),
    RGBColor(30, 90, 200),
    RGBColor(40, 150, 60),
];

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped with the crate; a failure would
        // only leave text unrendered.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/fonts/DejaVuSans.ttf"),
        );
    });
}

/// At most `n` evenly spaced points of a series (plots need no more than a few thousand).
pub fn thin(points: Vec<(f64, f64)>, n: usize) -> Vec<(f64, f64)> {
    let step = points.len().div_ceil(n.max(1)).max(1);
    points.into_iter().step_by(step).collect()
}

/// Draws with `draw` on a canvas of `size` pixels (black until drawn on) and writes it as a PNG at
/// `path`: 8-bit RGB, fast compression, adaptive filtering.
pub fn png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), Box<dyn Error>>,
) -> Result<(), Box<dyn Error>> {
    let (width, height) = size;
    let mut pixels = vec![0; width as usize * height as usize * 3];
    draw(BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area())?;
    let mut encoder = png::Encoder::new(BufWriter::new(File::create(path)?), width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::FilterType::Sub);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    encoder.write_header()?.write_image_data(&pixels)?;
    Ok(())
}

/// Draws `panels` stacked vertically into a PNG at `path`.
pub fn draw(path: &Path, title: &str, panels: &[Panel]) -> Result<(), Box<dyn Error>> {
    register_font();
    let height = 60 + 300 * panels.len() as u32;
    png(path, (1100, height), |root| {
        root.fill(&WHITE)?;
        let root = root.titled(title, ("sans-serif", 26))?;
        for (area, panel) in root.split_evenly((panels.len(), 1)).iter().zip(panels) {
            let (t0, t1) = panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
                    (a.min(t), b.max(t))
                });
            let (y0, y1) = panel
                .series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.1))
                .filter(|y| y.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
                    (a.min(y), b.max(y))
                });
            let (t0, t1) = if t0 < t1 { (t0, t1) } else { (0.0, 1.0) };
            let (t0, t1) = (t0 - 1e-9 * t1.abs().max(1.0), t1);
            let pad = if y1 > y0 {
                0.05 * (y1 - y0)
            } else {
                1e-6_f64.max(y0.abs() * 0.1)
            };
            let (y0, y1) = if y0.is_finite() {
                (y0 - pad, y1 + pad)
            } else {
                (-1.0, 1.0)
            };
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(80)
                .build_cartesian_2d(t0..t1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc(&panel.x_label)
                .y_desc(&panel.y_label)
                .label_style(("sans-serif", 14))
                .draw()?;
            for s in &panel.series {
                let color = s.color;
                chart
                    .draw_series(LineSeries::new(
                        s.points.iter().copied(),
                        color.stroke_width(2),
                    ))?
                    .label(&s.label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()?;
        }
        root.present()?;
        Ok(())
    })
}
