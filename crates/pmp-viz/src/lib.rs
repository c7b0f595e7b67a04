//! # pmp-viz
//!
//! PNG plots of gestures: a [`Figure`] is a grid of [`Panel`]s, each a set of [`Series`]
//! (lines, dashed lines, markers) with a title, axis labels and a legend. Rendering uses
//! plotters' bitmap backend and a bundled DejaVu Sans font, so no system font library is needed.
//!
//! ```no_run
//! use pmp_viz::{Figure, Panel, Series};
//! let t: Vec<f64> = (0..=100).map(|k| k as f64 / 100.0).collect();
//! let speed: Vec<(f64, f64)> = t.iter().map(|&t| (t, 30.0 * t * t * (1.0 - t) * (1.0 - t))).collect();
//! let panel = Panel::new("speed").x_label("t (s)").y_label("|v| (m/s)").with(Series::line("hand", speed));
//! Figure::new(1).with(panel).save_png("speed.png").unwrap();
//! ```
//!
//! (Over 500 lines: one small plotting vocabulary, figure, panel and series, kept in one file
//! so that it reads as one.)

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{Color as _, FontStyle};

/// Why a figure could not be drawn or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VizError {
    /// The bundled font could not be registered (should not happen: it is compiled in).
    #[error("cannot register the bundled font")]
    Font,
    /// A figure without panels, or with a zero size.
    #[error("figure: {0}")]
    Empty(String),
    /// The drawing backend or the PNG encoder failed.
    #[error("cannot draw `{path}`: {reason}")]
    Draw { path: String, reason: String },
    /// The PNG file could not be written (it keeps its old content, or stays absent).
    #[error(transparent)]
    Write(#[from] pmp_io::WriteError),
}

/// An RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Color(pub u8, pub u8, pub u8);

/// The default colour cycle (matplotlib's "tab10", which reads well on white).
pub const PALETTE: [Color; 10] = [
    Color(31, 119, 180),
    Color(214, 39, 40),
    Color(44, 160, 44),
    Color(255, 127, 14),
    Color(148, 103, 189),
    Color(140, 86, 75),
    Color(227, 119, 194),
    Color(127, 127, 127),
    Color(188, 189, 34),
    Color(23, 190, 207),
];

/// Neutral grey, for reference lines (Γ, chords, targets).
pub const GREY: Color = Color(110, 110, 110);

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A solid polyline of the given width (px).
    Line(u32),
    /// A dashed polyline of the given width (px).
    Dashed(u32),
    /// Filled circles of the given radius (px) at each point.
    Markers(u32),
    /// Crosses of the given half-size (px) at each point.
    Crosses(u32),
}

/// One data series of a panel. Non-finite points are skipped (a line is broken there).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    label: Option<String>,
    points: Vec<(f64, f64)>,
    style: Style,
    color: Option<Color>,
}

impl Series {
    fn new(label: &str, points: Vec<(f64, f64)>, style: Style) -> Self {
        let label = (!label.is_empty()).then(|| label.to_owned());
        Self { label, points, style, color: None }
    }

    /// A solid line; an empty `label` keeps it out of the legend.
    pub fn line(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Style::Line(2))
    }

    /// A dashed line.
    pub fn dashed(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Style::Dashed(2))
    }

    /// Filled circle markers.
    pub fn markers(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Style::Markers(5))
    }

    /// Cross markers.
    pub fn crosses(label: &str, points: Vec<(f64, f64)>) -> Self {
        Self::new(label, points, Style::Crosses(6))
    }

    /// Sets the colour (default: the next one of [`PALETTE`] in the panel).
    pub fn color(mut self, color: Color) -> Self {
        self.color = Some(color);
        self
    }

    /// Sets the style (width or size included).
    pub fn style(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// The points.
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }
}

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    #[default]
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
    /// No legend.
    Hidden,
}

/// One plot: axes, labels, series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    title: String,
    x_label: String,
    y_label: String,
    series: Vec<Series>,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    equal_aspect: bool,
    log: (bool, bool),
    legend: Legend,
}

impl Panel {
    /// An empty panel titled `title`.
    pub fn new(title: &str) -> Self {
        Self { title: title.to_owned(), ..Self::default() }
    }

    /// The panel's title.
    pub fn name(&self) -> &str {
        &self.title
    }

    /// The x axis label (with its unit, e.g. "t (s)").
    pub fn x_label(mut self, label: &str) -> Self {
        self.x_label = label.to_owned();
        self
    }

    /// The y axis label.
    pub fn y_label(mut self, label: &str) -> Self {
        self.y_label = label.to_owned();
        self
    }

    /// Adds a series.
    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Adds a series in place.
    pub fn push(&mut self, series: Series) {
        self.series.push(series);
    }

    /// Fixes the x range (default: the data's, padded by 5 %).
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the y range.
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Same scale on both axes (paths in a plane).
    pub fn equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    /// Logarithmic axes (points with a non-positive coordinate on a log axis are skipped).
    pub fn log_log(mut self) -> Self {
        self.log = (true, true);
        self
    }

    /// Logarithmic y axis only.
    pub fn log_y(mut self) -> Self {
        self.log.1 = true;
        self
    }

    /// Where the legend goes.
    pub fn legend(mut self, legend: Legend) -> Self {
        self.legend = legend;
        self
    }

    /// The series.
    pub fn series(&self) -> &[Series] {
        &self.series
    }

    fn usable(&self, p: &(f64, f64)) -> bool {
        p.0.is_finite() && p.1.is_finite() && (!self.log.0 || p.0 > 0.0) && (!self.log.1 || p.1 > 0.0)
    }

    /// Data bounds ((x_lo, x_hi), (y_lo, y_hi)) over the usable points, before padding.
    fn bounds(&self) -> ((f64, f64), (f64, f64)) {
        let mut b = ((f64::INFINITY, f64::NEG_INFINITY), (f64::INFINITY, f64::NEG_INFINITY));
        for p in self.series.iter().flat_map(|s| &s.points).filter(|p| self.usable(p)) {
            b.0 = (b.0.0.min(p.0), b.0.1.max(p.0));
            b.1 = (b.1.0.min(p.1), b.1.1.max(p.1));
        }
        b
    }
}

/// Pads a data range by 5 % each side (log axes: by a factor), and widens a degenerate one.
fn padded((lo, hi): (f64, f64), log: bool) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        let (a, b) = (lo.log10(), hi.log10());
        let pad = ((b - a) * 0.05).max(0.05);
        return (10f64.powf(a - pad), 10f64.powf(b + pad));
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let half = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - half, hi + half);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// A grid of panels, filled row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    title: Option<String>,
    columns: usize,
    panel_size: (u32, u32),
    panels: Vec<Panel>,
}

const TITLE_HEIGHT: u32 = 40;
const FONT: &str = "sans-serif";

fn register_font() -> Result<(), VizError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok());
    if ok { Ok(()) } else { Err(VizError::Font) }
}

fn rgb(c: Color) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

impl Figure {
    /// An empty figure with `columns` panels per row (at least 1).
    pub fn new(columns: usize) -> Self {
        Self { title: None, columns: columns.max(1), panel_size: (560, 400), panels: Vec::new() }
    }

    /// A title across the top.
    pub fn title(mut self, title: &str) -> Self {
        self.title = Some(title.to_owned());
        self
    }

    /// The size of each panel in pixels (default 560 × 400).
    pub fn panel_size(mut self, width: u32, height: u32) -> Self {
        self.panel_size = (width, height);
        self
    }

    /// Adds a panel.
    pub fn with(mut self, panel: Panel) -> Self {
        self.panels.push(panel);
        self
    }

    /// Adds a panel in place.
    pub fn push(&mut self, panel: Panel) {
        self.panels.push(panel);
    }

    /// The panels.
    pub fn panels(&self) -> &[Panel] {
        &self.panels
    }

    /// The whole image size in pixels.
    pub fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(self.columns) as u32;
        let columns = self.columns.min(self.panels.len().max(1)) as u32;
        let title = if self.title.is_some() { TITLE_HEIGHT } else { 0 };
        (columns * self.panel_size.0, rows * self.panel_size.1 + title)
    }

    /// Draws the figure into an RGB buffer (3 bytes a pixel, row-major), of [`size`](Self::size).
    pub fn render_rgb(&self) -> Result<Vec<u8>, VizError> {
        self.render("<memory>").map(|(buffer, _)| buffer)
    }

    /// The RGB buffer and its size; `name` is the file named in a drawing error.
    fn render(&self, name: &str) -> Result<(Vec<u8>, (u32, u32)), VizError> {
        let (w, h) = self.check()?;
        let mut buffer = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
            self.draw(&root, name)?;
        }
        Ok((buffer, (w, h)))
    }

    /// Draws the figure and writes it as a PNG file, atomically (pmp-io): a reader sees the
    /// old file or the new one complete, never a part of it.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<(), VizError> {
        let path = path.as_ref();
        // Encoded here rather than by plotters, which opens the file itself: so every failure of
        // the file (no folder, a full disk) is a typed pmp-io error, and the bytes go through the
        // same temporary-fsync-rename as every other output.
        let png = self.png_named(&path.display().to_string())?;
        pmp_io::write(path, png)?;
        Ok(())
    }

    /// Draws the figure and encodes it as PNG bytes, for a caller that writes the file with
    /// others (`pmp run` lands gesture.png with its report in one `pmp_io::Batch`).
    pub fn png(&self) -> Result<Vec<u8>, VizError> {
        self.png_named("<memory>")
    }

    fn png_named(&self, name: &str) -> Result<Vec<u8>, VizError> {
        let (buffer, (w, h)) = self.render(name)?;
        encode_png(&buffer, w, h).map_err(|e| VizError::Draw { path: name.to_owned(), reason: e.to_string() })
    }

    fn check(&self) -> Result<(u32, u32), VizError> {
        register_font()?;
        if self.panels.is_empty() {
            return Err(VizError::Empty("no panels".into()));
        }
        let (w, h) = self.size();
        if self.panel_size.0 < 100 || self.panel_size.1 < 100 || w > 20_000 || h > 20_000 {
            return Err(VizError::Empty(format!("panel size {:?} out of [100, 20000] px", self.panel_size)));
        }
        Ok((w, h))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, path: &str) -> Result<(), VizError> {
        let err = |e: &dyn std::fmt::Display| VizError::Draw { path: path.to_owned(), reason: e.to_string() };
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let area = match &self.title {
            Some(title) => {
                let (top, rest) = root.split_vertically(TITLE_HEIGHT);
                top.titled(title, (FONT, 24).into_font()).map_err(|e| err(&e))?;
                rest
            }
            None => root.clone(),
        };
        let rows = self.panels.len().div_ceil(self.columns);
        let cells = area.split_evenly((rows, self.columns.min(self.panels.len())));
        for (panel, cell) in self.panels.iter().zip(&cells) {
            draw_panel(panel, cell).map_err(|e| err(&e))?;
        }
        Ok(())
    }
}

/// An RGB buffer as PNG bytes, with the settings of the image crate's encoder that plotters
/// used before (default compression, adaptive filtering).
fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(out)
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw_panel<DB: DrawingBackend>(panel: &Panel, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
    let mut bounds = panel.bounds();
    if panel.equal_aspect && bounds.0.1 > bounds.0.0 && bounds.1.1 == bounds.1.0 {
        // A flat path: the aspect rule below gives y the x scale (not the ±1 of a lone value).
        bounds.1 = (bounds.1.0 - 1e-9, bounds.1.1 + 1e-9);
    }
    if panel.equal_aspect && bounds.1.1 > bounds.1.0 && bounds.0.1 == bounds.0.0 {
        bounds.0 = (bounds.0.0 - 1e-9, bounds.0.1 + 1e-9);
    }
    let mut x = panel.x_range.unwrap_or_else(|| padded(bounds.0, panel.log.0));
    let mut y = panel.y_range.unwrap_or_else(|| padded(bounds.1, panel.log.1));
    let (w, h) = area.dim_in_pixel();
    let (plot_w, plot_h) = (w.saturating_sub(90).max(1) as f64, h.saturating_sub(90).max(1) as f64);
    if panel.equal_aspect && !panel.log.0 && !panel.log.1 {
        // Widen the range whose metres per pixel are smaller.
        let (sx, sy) = ((x.1 - x.0) / plot_w, (y.1 - y.0) / plot_h);
        if sx < sy {
            let c = 0.5 * (x.0 + x.1);
            x = (c - 0.5 * sy * plot_w, c + 0.5 * sy * plot_w);
        } else {
            let c = 0.5 * (y.0 + y.1);
            y = (c - 0.5 * sx * plot_h, c + 0.5 * sx * plot_h);
        }
    }
    let mut builder = ChartBuilder::on(area);
    builder.margin(10).margin_right(18).x_label_area_size(42).y_label_area_size(70).caption(&panel.title, (FONT, 18));
    match panel.log {
        (true, true) => {
            let mut chart = builder.build_cartesian_2d((x.0..x.1).log_scale(), (y.0..y.1).log_scale())?;
            chart
                .configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .x_desc(&panel.x_label)
                .y_desc(&panel.y_label)
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 15))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()?;
            draw_series(panel, &mut chart)
        }
        (false, true) => {
            let mut chart = builder.build_cartesian_2d(x.0..x.1, (y.0..y.1).log_scale())?;
            chart
                .configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .x_desc(&panel.x_label)
                .y_desc(&panel.y_label)
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 15))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()?;
            draw_series(panel, &mut chart)
        }
        _ => {
            let mut chart = builder.build_cartesian_2d(x.0..x.1, y.0..y.1)?;
            chart
                .configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(BLACK.mix(0.08))
                .x_desc(&panel.x_label)
                .y_desc(&panel.y_label)
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 15))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()?;
            draw_series(panel, &mut chart)
        }
    }
}

/// A tick label without float noise ("0.30000000000000004" → "0.3").
fn tick(v: f64) -> String {
    // Ticks are multiples of a round step: a value this small is a zero with round-off.
    if v.abs() < 1e-12 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_owned() }
}

fn draw_series<'c, DB, X, Y>(panel: &Panel, chart: &mut ChartContext<'c, DB, Cartesian2d<X, Y>>) -> DrawResult<DB>
where
    DB: DrawingBackend + 'c,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let mut any_label = false;
    for (i, s) in panel.series.iter().enumerate() {
        let color = rgb(s.color.unwrap_or(PALETTE[i % PALETTE.len()]));
        // Break lines at skipped points.
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for p in &s.points {
            if panel.usable(p) {
                runs.last_mut().expect("non-empty").push(*p);
            } else if !runs.last().expect("non-empty").is_empty() {
                runs.push(Vec::new());
            }
        }
        let mut label = s.label.as_deref();
        for run in runs.into_iter().filter(|r| !r.is_empty()) {
            let anno = match s.style {
                Style::Line(w) => chart.draw_series(LineSeries::new(run, color.stroke_width(w)))?,
                Style::Dashed(w) => chart.draw_series(DashedLineSeries::new(run, 8, 5, color.stroke_width(w)))?,
                Style::Markers(r) => chart.draw_series(run.into_iter().map(|p| Circle::new(p, r, color.filled())))?,
                Style::Crosses(r) => {
                    chart.draw_series(run.into_iter().map(|p| Cross::new(p, r, color.stroke_width(2))))?
                }
            };
            // Only the first run of a series enters the legend.
            let Some(text) = label.take() else { continue };
            any_label = true;
            let style = s.style;
            anno.label(text).legend(move |(x, y)| match style {
                Style::Markers(_) => Circle::new((x + 10, y), 4, color.filled()).into_dyn(),
                Style::Crosses(_) => Cross::new((x + 10, y), 5, color.stroke_width(2)).into_dyn(),
                Style::Dashed(_) => PathElement::new(vec![(x, y), (x + 8, y)], color.stroke_width(2)).into_dyn(),
                Style::Line(_) => PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)).into_dyn(),
            });
        }
    }
    let position = match panel.legend {
        Legend::Hidden => return Ok(()),
        Legend::UpperRight => SeriesLabelPosition::UpperRight,
        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        Legend::LowerRight => SeriesLabelPosition::LowerRight,
        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
    };
    if any_label {
        chart
            .configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font((FONT, 13))
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine() -> Vec<(f64, f64)> {
        (0..200).map(|k| (k as f64 * 0.05, (k as f64 * 0.05).sin())).collect()
    }

    #[test]
    fn renders_many_colours() {
        let panel = Panel::new("sine").x_label("t (s)").y_label("y (m)").with(Series::line("sin", sine()));
        let fig = Figure::new(2).title("test").with(panel.clone()).with(panel.legend(Legend::LowerLeft));
        let rgb = fig.render_rgb().unwrap();
        let (w, h) = fig.size();
        assert_eq!(rgb.len(), (w * h * 3) as usize);
        let mut colours: Vec<[u8; 3]> = rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        colours.sort_unstable();
        colours.dedup();
        // White, black text, the series colour and antialiased shades of all of them.
        assert!(colours.len() > 20, "{} colours", colours.len());
        let non_white = rgb.chunks(3).filter(|c| c != &[255, 255, 255]).count();
        assert!(non_white > (w * h / 50) as usize, "{non_white} drawn pixels");
    }

    #[test]
    fn empty_figure_and_bad_size_are_errors() {
        assert!(matches!(Figure::new(1).render_rgb(), Err(VizError::Empty(_))));
        let tiny = Figure::new(1).panel_size(10, 10).with(Panel::new("x"));
        assert!(matches!(tiny.render_rgb(), Err(VizError::Empty(_))));
    }

    #[test]
    fn degenerate_and_non_finite_data_still_draw() {
        let flat = vec![(0.0, 1.0), (1.0, 1.0), (f64::NAN, 2.0), (2.0, 1.0)];
        let panel = Panel::new("flat").with(Series::markers("m", flat)).equal_aspect();
        let log = Panel::new("log").log_log().with(Series::line("l", vec![(0.0, 1.0), (1.0, 10.0), (10.0, 100.0)]));
        let empty = Panel::new("empty");
        Figure::new(3).with(panel).with(log).with(empty).render_rgb().unwrap();
        assert_eq!(padded((1.0, 1.0), false), (0.9, 1.1));
        assert_eq!(padded((0.0, 0.0), false), (-1.0, 1.0));
    }

    #[test]
    fn ticks_have_no_float_noise() {
        assert_eq!(tick(0.30000000000000004), "0.3");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(-1.1e-16), "0");
        assert_eq!(tick(2.0), "2");
        assert_eq!(tick(1.5e-5), "1.5e-5");
    }

    #[test]
    fn unwritable_path_is_an_error() {
        let fig = Figure::new(1).with(Panel::new("p").with(Series::line("a", sine())));
        let e = fig.save_png("/nonexistent-dir/x.png").unwrap_err();
        let VizError::Write(w) = &e else { panic!("{e}") };
        assert_eq!(w.path(), Path::new("/nonexistent-dir/x.png"));
        assert!(e.to_string().contains("/nonexistent-dir/x.png"), "{e}");
    }

    #[test]
    fn a_saved_figure_decodes_to_its_rendering() {
        let fig = Figure::new(1).with(Panel::new("p").with(Series::line("a", sine())));
        let dir = std::env::temp_dir().join(format!("pmp-viz-save-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("x.png");
        fig.save_png(&path).unwrap();
        let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut pixels = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut pixels).unwrap();
        assert_eq!((info.width, info.height), fig.size());
        assert_eq!(&pixels[..info.buffer_size()], fig.render_rgb().unwrap().as_slice());
        // Nothing left beside it but the file itself.
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["x.png"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
