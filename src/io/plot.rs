//! Line plots as PNG, in pure Rust: plotters' bitmap backend with the bundled DejaVu Sans font
//! (`assets/fonts`, Bitstream Vera licence), so no system font library is needed.

use super::IoError;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    Line,
    Dashed,
    Points,
}

/// One named series of `(x, y)` points.
#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    /// Index into a fixed palette, so that a numerical series and its closed form can share
    /// a colour.
    pub colour: usize,
}

/// A plot: title, axis labels, series; axes fitted to the data unless given.
#[derive(Debug, Clone)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub log_x: bool,
    pub log_y: bool,
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if log {
        return (lo / 1.5, hi * 1.5);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1e-30)
    };
    (lo - pad, hi + pad)
}

/// Writes the plot as a PNG of 900 x 600 pixels at `path`, creating its folder.
pub fn write_png(path: &Path, plot: &Plot) -> Result<(), IoError> {
    REGISTER.call_once(|| {
        // Only fails for a malformed font, which the bundled one is not.
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| IoError::new(path, e))?;
    }
    let err = |e: &dyn std::fmt::Display| IoError::new(path, e);
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let xs = plot
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = plot
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1));
    let (x0, x1) = range(xs, plot.log_x);
    let (y0, y1) = range(ys, plot.log_y);
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(&plot.title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80);
    macro_rules! draw {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(plot.x_label.as_str())
                .y_desc(plot.y_label.as_str())
                .label_style(("sans-serif", 15))
                .draw()
                .map_err(|e| err(&e))?;
            for s in &plot.series {
                let c = PALETTE[s.colour % PALETTE.len()];
                let pts = s.points.iter().copied();
                let anno = match s.mark {
                    Mark::Line => chart
                        .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                        .map_err(|e| err(&e))?,
                    Mark::Dashed => chart
                        .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))
                        .map_err(|e| err(&e))?,
                    Mark::Points => chart
                        .draw_series(pts.map(|p| Circle::new(p, 5, c.filled())))
                        .map_err(|e| err(&e))?,
                };
                anno.label(s.name.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .draw()
                .map_err(|e| err(&e))?;
        }};
    }
    match (plot.log_x, plot.log_y) {
        (false, false) => draw!(
            builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(&e))?
        ),
        (true, false) => draw!(
            builder
                .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                .map_err(|e| err(&e))?
        ),
        (false, true) => draw!(
            builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(|e| err(&e))?
        ),
        (true, true) => draw!(
            builder
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(|e| err(&e))?
        ),
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_png_with_log_axes() {
        let dir = std::env::temp_dir().join(format!("quicksand-plot-{}", std::process::id()));
        let path = dir.join("p.png");
        let plot = Plot {
            title: "f = 150/Gr + 1.75".into(),
            x_label: "Gr".into(),
            y_label: "f".into(),
            series: vec![Series {
                name: "Ergun".into(),
                points: (1..50)
                    .map(|k| (k as f64, 150.0 / k as f64 + 1.75))
                    .collect(),
                mark: Mark::Line,
                colour: 0,
            }],
            log_x: true,
            log_y: true,
        };
        write_png(&path, &plot).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
