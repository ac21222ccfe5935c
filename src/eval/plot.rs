//! Line and point plots written as PNG and SVG (plotters), for error curves, the noise
//! curve, repeatability and the symmetry space. Text needs a TrueType font: `SYMFLOW_FONT`,
//! else the first DejaVu/Liberation sans face found under the usual system font folders.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::FontStyle;

/// One series.
#[derive(Clone, Debug)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// `(x, y)` points in order.
    pub points: Vec<(f64, f64)>,
    /// Draw markers only (no connecting line).
    pub markers_only: bool,
}

/// A whole plot.
#[derive(Clone, Debug)]
pub struct PlotSpec {
    /// Title above the plot.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// X range (`None`: from the data).
    pub x_range: Option<(f64, f64)>,
    /// Y range (`None`: from the data).
    pub y_range: Option<(f64, f64)>,
    /// The series.
    pub lines: Vec<Line>,
    /// Names for integer y values (rows of a strip plot); empty: numeric labels.
    pub y_names: Vec<String>,
}

/// Colours that stay apart on white (Tableau 10).
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// A plot could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// No usable font.
    #[error(
        "no TrueType font found for plot text (looked in SYMFLOW_FONT and {0}); install \
         fonts-dejavu-core or set SYMFLOW_FONT=/path/to/font.ttf"
    )]
    NoFont(String),
    /// Drawing or writing failed.
    #[error("{path}: {msg}")]
    Draw {
        /// The file.
        path: PathBuf,
        /// What failed.
        msg: String,
    },
}

const FONT_DIRS: &[&str] = &[
    "/usr/share/fonts",
    "/usr/local/share/fonts",
    "/Library/Fonts",
];
const FONT_NAMES: &[&str] = &[
    "DejaVuSans.ttf",
    "LiberationSans-Regular.ttf",
    "Arial.ttf",
    "FreeSans.ttf",
];

fn find_font(dir: &Path, depth: usize) -> Option<PathBuf> {
    let entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    for name in FONT_NAMES {
        if let Some(p) = entries
            .iter()
            .find(|p| p.file_name().is_some_and(|n| n == *name))
        {
            return Some(p.clone());
        }
    }
    if depth == 0 {
        return None;
    }
    entries
        .iter()
        .filter(|p| p.is_dir())
        .find_map(|p| find_font(p, depth - 1))
}

/// Registers a font for `sans-serif` once per process.
fn ensure_font() -> Result<(), PlotError> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let path = std::env::var_os("SYMFLOW_FONT")
            .map(PathBuf::from)
            .or_else(|| FONT_DIRS.iter().find_map(|d| find_font(Path::new(d), 3)))
            .ok_or_else(|| FONT_DIRS.join(", "))?;
        let bytes = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| format!("{} is not a usable TrueType font", path.display()))?;
        tracing::debug!("plot font: {}", path.display());
        Ok(())
    })
    .clone()
    .map_err(PlotError::NoFont)
}

fn range(spec: Option<(f64, f64)>, values: impl Iterator<Item = f64>) -> (f64, f64) {
    if let Some(r) = spec {
        return r;
    }
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    spec: &PlotSpec,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let xr = range(
        spec.x_range,
        spec.lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)),
    );
    let yr = range(
        spec.y_range,
        spec.lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)),
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(&spec.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(|e| e.to_string())?;
    let names = &spec.y_names;
    let y_fmt = |y: &f64| {
        if names.is_empty() {
            format!("{y:.2}")
        } else if (y - y.round()).abs() < 1e-9 && *y >= 0.0 {
            names.get(y.round() as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&spec.x_label)
        .y_desc(&spec.y_label)
        .label_style(("sans-serif", 14))
        .y_label_formatter(&y_fmt);
    if !names.is_empty() {
        mesh.y_labels(names.len() + 2);
    }
    mesh.draw().map_err(|e| e.to_string())?;
    for (i, line) in spec.lines.iter().enumerate() {
        let color = COLOURS[i % COLOURS.len()].to_rgba();
        let pts = line
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite());
        let series = if line.markers_only {
            chart
                .draw_series(pts.map(|p| Circle::new(p, 4, color.filled())))
                .map_err(|e| e.to_string())?
        } else {
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|e| e.to_string())?
        };
        series
            .label(line.label.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 16, y + 4)], color.filled()));
    }
    if spec.lines.len() > 1 || spec.lines.iter().any(|l| !l.label.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `spec` to `<stem>.png` (900×600) and `<stem>.svg`; returns both paths.
///
/// # Errors
/// No font, or the files cannot be written.
pub fn line_plot(stem: &Path, spec: &PlotSpec) -> Result<[PathBuf; 2], PlotError> {
    ensure_font()?;
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    draw(
        BitMapBackend::new(&png, (900, 600)).into_drawing_area(),
        spec,
    )
    .map_err(|msg| PlotError::Draw {
        path: png.clone(),
        msg,
    })?;
    draw(SVGBackend::new(&svg, (900, 600)).into_drawing_area(), spec).map_err(|msg| {
        PlotError::Draw {
            path: svg.clone(),
            msg,
        }
    })?;
    Ok([png, svg])
}
