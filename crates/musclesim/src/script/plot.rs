//! Line and scatter plots as SVG (plotters' SVG backend: no system fonts needed).
//!
//! PNG is not offered: plotters' bitmap backend draws text only through a font backend
//! (`ttf`, which builds against fontconfig and loads the system's fonts, or `ab_glyph` with
//! a font file shipped in the repository); SVG keeps the build free of both.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};

/// One series of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values.
    pub y: Vec<f64>,
    /// Draw points instead of a line.
    pub points: bool,
}

/// A figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Series.
    pub series: Vec<Series>,
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

/// Draw `fig` into the SVG file `path`.
pub fn draw(path: &Path, fig: &Figure) -> Result<()> {
    let perr = |e: String| Error::Plot {
        path: path.to_owned(),
        msg: e,
    };
    if path.extension().and_then(|s| s.to_str()) != Some("svg") {
        return Err(perr(
            "only .svg output is supported (PNG needs a font backend, see docs/master.md)".into(),
        ));
    }
    for s in &fig.series {
        if s.x.len() != s.y.len() {
            return Err(perr(format!(
                "series '{}' has {} x and {} y values",
                s.name,
                s.x.len(),
                s.y.len()
            )));
        }
    }
    let (x0, x1) = range(fig.series.iter().flat_map(|s| s.x.iter().copied()));
    let (y0, y1) = range(fig.series.iter().flat_map(|s| s.y.iter().copied()));
    let root = SVGBackend::new(path, (800, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| perr(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&fig.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| perr(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc(fig.x_label.as_str())
        .y_desc(fig.y_label.as_str())
        .draw()
        .map_err(|e| perr(e.to_string()))?;
    for (k, s) in fig.series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let pts: Vec<(f64, f64)> =
            s.x.iter()
                .copied()
                .zip(s.y.iter().copied())
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .collect();
        let anno = if s.points {
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                .map_err(|e| perr(e.to_string()))?
        } else {
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|e| perr(e.to_string()))?
        };
        if !s.name.is_empty() {
            anno.label(s.name.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
            });
        }
    }
    if fig.series.iter().any(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| perr(e.to_string()))?;
    }
    root.present().map_err(|e| perr(e.to_string()))?;
    Ok(())
}
