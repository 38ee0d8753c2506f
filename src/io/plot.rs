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

/// Six colours for series, then a near-black one (index 6) for references.
const PALETTE: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(40, 40, 40),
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
                // A value that is not finite (a volume with no particle in it) breaks the line.
                let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
                let runs: Vec<&[(f64, f64)]> = s
                    .points
                    .split(|p| !finite(p))
                    .filter(|r| !r.is_empty())
                    .collect();
                macro_rules! draw_run {
                    ($pts:expr) => {
                        match s.mark {
                            Mark::Line => chart
                                .draw_series(LineSeries::new($pts, c.stroke_width(2)))
                                .map_err(|e| err(&e))?,
                            Mark::Dashed => chart
                                .draw_series(DashedLineSeries::new($pts, 8, 5, c.stroke_width(2)))
                                .map_err(|e| err(&e))?,
                            Mark::Points => chart
                                .draw_series($pts.map(|p| Circle::new(p, 5, c.filled())))
                                .map_err(|e| err(&e))?,
                        }
                    };
                }
                for run in runs.iter().skip(1) {
                    draw_run!(run.iter().copied());
                }
                let anno = draw_run!(runs.first().copied().unwrap_or(&[]).iter().copied());
                // The legend shows each series as it is drawn; pieces a mark does not use lie
                // inside the ones it does.
                let mark = s.mark;
                anno.label(s.name.as_str()).legend(move |(x, y)| {
                    let style = c.stroke_width(2);
                    let (p, q, r) = match mark {
                        Mark::Line => (((0, 0), (24, 0)), ((0, 0), (24, 0)), 0),
                        Mark::Dashed => (((0, 0), (8, 0)), ((14, 0), (24, 0)), 0),
                        Mark::Points => (((12, 0), (12, 0)), ((12, 0), (12, 0)), 5),
                    };
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![p.0, p.1], style)
                        + PathElement::new(vec![q.0, q.1], style)
                        + Circle::new((12, 0), r, c.filled())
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

/// One contact of a network picture: the two grain centres (mm, in the picture's plane) and
/// its weight (the normal force, N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub a: (f64, f64),
    pub b: (f64, f64),
    pub weight: f64,
}

/// Writes a contact network picture (paper Fig. 11) as a PNG at `path`: each segment drawn
/// between its grain centres, its line width in proportion to its weight (the largest 8
/// pixels), at equal scales on both axes (mm).
pub fn write_network_png(path: &Path, title: &str, segments: &[Segment]) -> Result<(), IoError> {
    REGISTER.call_once(|| {
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| IoError::new(path, e))?;
    }
    let err = |e: &dyn std::fmt::Display| IoError::new(path, e);
    let (x0, x1) = range(segments.iter().flat_map(|s| [s.a.0, s.b.0]), false);
    let (z0, z1) = range(segments.iter().flat_map(|s| [s.a.1, s.b.1]), false);
    let width = 640u32;
    let plot_w = (width - 110) as f64;
    let height = ((plot_w * (z1 - z0) / (x1 - x0).max(1e-12)) as u32 + 110).clamp(300, 1600);
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, z0..z1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (mm, model)")
        .y_desc("z (mm, model)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(&e))?;
    let most = segments.iter().map(|s| s.weight).fold(0.0, f64::max);
    chart
        .draw_series(segments.iter().filter(|s| s.weight > 0.0).map(|s| {
            let w = (8.0 * s.weight / most).round().max(1.0) as u32;
            PathElement::new(vec![s.a, s.b], BLACK.stroke_width(w))
        }))
        .map_err(|e| err(&e))?;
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
