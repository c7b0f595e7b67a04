//! # pmp-viz
//!
//! PNG plots of gestures: a [`Figure`] is a grid of [`Panel`]s under a title and lines of
//! notes, each panel a set of [`Series`] (lines, dashed lines, markers) with a title, axis labels
//! and a legend, by default in a corner free of data or else above the plot ([`Legend::Auto`]).
//! Rendering uses plotters' bitmap backend and a bundled DejaVu Sans font, so no system font
//! library is needed.
//!
//! ```no_run
//! use pmp_viz::{Figure, Panel, Series};
//! let t: Vec<f64> = (0..=100).map(|k| k as f64 / 100.0).collect();
//! let speed: Vec<(f64, f64)> = t.iter().map(|&t| (t, 30.0 * t * t * (1.0 - t) * (1.0 - t))).collect();
//! let panel = Panel::new("speed").x_label("t (s)").y_label("|v| (m/s)").with(Series::line("hand", speed));
//! Figure::new(1).with(panel).save_png("speed.png").unwrap();
//! ```
//!
//! `draw` holds how one panel is drawn (layout, ranges, series, legend placement); this file the
//! vocabulary (figure, panel, series, legend, colours) and the figure's layout.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{Color as _, FontDesc, FontFamily, FontStyle};

mod draw;
use draw::*;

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

    /// The legend label (`None`: kept out of the legend).
    pub fn label(&self) -> Option<&str> {
        self.label.as_deref()
    }
}

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// The first corner, in the order of the four below, where the legend covers no data
    /// ([`legend_corner`]); above the plot if there is none.
    #[default]
    Auto,
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
    /// Above the plotting area, outside it, in as many columns as fit its width (the plot is
    /// made shorter to make room).
    Above,
    /// No legend.
    Hidden,
}

/// The corner of a plot `plot` = (width, height) px where a legend box of `size` px, `inset` px
/// from both edges, covers none of `points` (px from the plot's upper left corner, y down),
/// tried in the order upper right, upper left, lower right, lower left; `None` if every corner
/// covers some (or the box does not fit).
pub fn legend_corner(plot: (f64, f64), size: (f64, f64), inset: f64, points: &[(f64, f64)]) -> Option<Legend> {
    if size.0 + 2.0 * inset > plot.0 || size.1 + 2.0 * inset > plot.1 {
        return None;
    }
    let corners = [
        (Legend::UpperRight, (plot.0 - inset - size.0, inset)),
        (Legend::UpperLeft, (inset, inset)),
        (Legend::LowerRight, (plot.0 - inset - size.0, plot.1 - inset - size.1)),
        (Legend::LowerLeft, (inset, plot.1 - inset - size.1)),
    ];
    corners.into_iter().find_map(|(corner, (x, y))| {
        let inside = |p: &(f64, f64)| p.0 >= x && p.0 <= x + size.0 && p.1 >= y && p.1 <= y + size.1;
        (!points.iter().any(inside)).then_some(corner)
    })
}

/// A readable axis label for the direction `d` in the world (a plot plane's axis), in metres:
/// `x (m)` along a world axis, else the nearest world axis and the tilt away from it, to whole
/// degrees, e.g. `x tilted 36° toward +z (m)` for (0.81, 0, 0.59), or
/// `−y tilted 20° toward +x and +z (m)` when the tilt leans on both other axes.
pub fn direction_label(d: [f64; 3]) -> String {
    const AXES: [&str; 3] = ["x", "y", "z"];
    let n = d.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(n.is_finite() && n > 0.0) {
        return "distance (m)".into();
    }
    let u = d.map(|v| v / n);
    let k = (0..3).max_by(|&a, &b| u[a].abs().total_cmp(&u[b].abs())).expect("three axes");
    let sign = |v: f64| if v < 0.0 { "−" } else { "+" };
    let main = format!("{}{}", if u[k] < 0.0 { "−" } else { "" }, AXES[k]);
    let tilt = u[k].abs().min(1.0).acos().to_degrees();
    // Rounded as printed: below half a degree the axis is the world's.
    if tilt < 0.5 {
        return format!("{main} (m)");
    }
    let others: Vec<usize> = (0..3).filter(|&i| i != k).collect();
    let r = tilt.to_radians().sin();
    // The tilt's own direction in the other two axes: one of them if it holds 94 % of it
    // (within 20°), else both.
    let (a, b) = (u[others[0]] / r, u[others[1]] / r);
    let toward = if a.abs() >= 0.94 {
        format!("{}{}", sign(a), AXES[others[0]])
    } else if b.abs() >= 0.94 {
        format!("{}{}", sign(b), AXES[others[1]])
    } else {
        format!("{}{} and {}{}", sign(a), AXES[others[0]], sign(b), AXES[others[1]])
    };
    format!("{main} tilted {tilt:.0}° toward {toward} (m)")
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
    /// An empty cell of the grid: nothing is drawn.
    blank: bool,
}

impl Panel {
    /// An empty panel titled `title`.
    pub fn new(title: &str) -> Self {
        Self { title: title.to_owned(), ..Self::default() }
    }

    /// An empty cell: nothing drawn, not even axes (see [`Figure::new_row`]).
    pub fn blank() -> Self {
        Self { blank: true, ..Self::default() }
    }

    /// Whether this is an empty cell.
    pub fn is_blank(&self) -> bool {
        self.blank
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

/// A grid of panels, filled row by row, under a title and lines of notes.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    title: Option<String>,
    notes: Vec<(String, Color)>,
    columns: usize,
    panel_size: (u32, u32),
    panels: Vec<Panel>,
}

const TITLE_HEIGHT: u32 = 40;
const FONT: &str = "sans-serif";
/// Notes: font size and line height (px), and the smaller ones used past [`NOTES_SHRINK`] lines.
const NOTE_FONT: (u32, u32) = (15, 20);
const NOTE_FONT_SMALL: (u32, u32) = (13, 16);
const NOTES_SHRINK: usize = 10;
/// Left and right margin of the notes, and the space under them (px).
const NOTE_MARGIN: u32 = 24;
const NOTE_PAD: u32 = 8;

/// `text` broken at spaces into lines no wider than `width` px by `measure` (a word wider than
/// that stays whole); continuation lines are indented by two spaces.
fn wrap(text: &str, width: f64, measure: &dyn Fn(&str) -> f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let candidate = if line.is_empty() { word.to_owned() } else { format!("{line} {word}") };
        if line.trim().is_empty() || measure(&candidate) <= width {
            line = candidate;
        } else {
            lines.push(std::mem::take(&mut line));
            line = format!("  {word}");
        }
    }
    lines.push(line);
    lines
}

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
        Self { title: None, notes: Vec::new(), columns: columns.max(1), panel_size: (560, 400), panels: Vec::new() }
    }

    /// Adds a line of notes under the title, printed as given in `color` (a line wider than the
    /// figure is wrapped at spaces; past ten lines all are set smaller).
    pub fn note(mut self, text: &str, color: Color) -> Self {
        self.push_note(text, color);
        self
    }

    /// Adds a line of notes in place.
    pub fn push_note(&mut self, text: &str, color: Color) {
        self.notes.push((text.to_owned(), color));
    }

    /// The notes as drawn: wrapped to the figure's width, with the font size and line height.
    fn note_lines(&self) -> (Vec<(String, Color)>, (u32, u32)) {
        if self.notes.is_empty() {
            return (Vec::new(), NOTE_FONT);
        }
        let width = f64::from(self.width().saturating_sub(2 * NOTE_MARGIN));
        let lay = |(size, _): (u32, u32)| -> Vec<(String, Color)> {
            let font = FontDesc::new(FontFamily::Name(FONT), f64::from(size), FontStyle::Normal);
            // Without the font (it failed to register: drawing fails anyway), about 0.6 em a character.
            let measure = |t: &str| {
                font.box_size(t).map_or(0.6 * f64::from(size) * t.chars().count() as f64, |(w, _)| f64::from(w))
            };
            self.notes.iter().flat_map(|(t, c)| wrap(t, width, &measure).into_iter().map(|l| (l, *c))).collect()
        };
        let _ = register_font();
        let lines = lay(NOTE_FONT);
        if lines.len() > NOTES_SHRINK { (lay(NOTE_FONT_SMALL), NOTE_FONT_SMALL) } else { (lines, NOTE_FONT) }
    }

    /// The height of the notes block (0 without notes).
    fn notes_height(&self) -> u32 {
        let (lines, (_, line)) = self.note_lines();
        if lines.is_empty() { 0 } else { lines.len() as u32 * line + NOTE_PAD }
    }

    fn width(&self) -> u32 {
        self.columns.min(self.panels.len().max(1)) as u32 * self.panel_size.0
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

    /// Leaves the rest of the current row empty, so that the next panel starts a row (panels
    /// meant side by side stay side by side); nothing if the row is full or no panel is in it.
    pub fn new_row(&mut self) {
        while !self.panels.len().is_multiple_of(self.columns) {
            self.panels.push(Panel::blank());
        }
    }

    /// The panels.
    pub fn panels(&self) -> &[Panel] {
        &self.panels
    }

    /// The whole image size in pixels.
    pub fn size(&self) -> (u32, u32) {
        let rows = self.panels.len().div_ceil(self.columns) as u32;
        let title = if self.title.is_some() { TITLE_HEIGHT } else { 0 };
        (self.width(), rows * self.panel_size.1 + title + self.notes_height())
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
        let mut area = match &self.title {
            Some(title) => {
                let (top, rest) = root.split_vertically(TITLE_HEIGHT);
                top.titled(title, (FONT, 24).into_font()).map_err(|e| err(&e))?;
                rest
            }
            None => root.clone(),
        };
        let (notes, (size, line)) = self.note_lines();
        if !notes.is_empty() {
            let (top, rest) = area.split_vertically(self.notes_height());
            for (k, (text, color)) in notes.iter().enumerate() {
                let style = (FONT, size).into_font().color(&rgb(*color));
                let y = (k as u32 * line + (line - size) / 2) as i32;
                top.draw(&Text::new(text.as_str(), (NOTE_MARGIN as i32, y), style)).map_err(|e| err(&e))?;
            }
            area = rest;
        }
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

    /// Notes make the figure taller by a line each (wrapped lines count twice), and past ten
    /// lines they are set smaller so that a long list does not take a panel's height.
    #[test]
    fn notes_are_wrapped_and_shrunk() {
        let panel = Panel::new("p").with(Series::line("a", sine()));
        let bare = Figure::new(2).title("t").with(panel.clone()).with(panel.clone());
        let (w, h) = bare.size();
        let one = bare.clone().note("reached: yes", Color(0, 0, 0));
        assert_eq!(one.size(), (w, h + NOTE_FONT.1 + NOTE_PAD));
        let long = "word ".repeat(80);
        let wrapped = bare.clone().note(&long, Color(0, 0, 0));
        let (lines, _) = wrapped.note_lines();
        assert!(lines.len() >= 2, "{lines:?}");
        assert!(lines[1..].iter().all(|(l, _)| l.starts_with("  word")), "{lines:?}");
        assert_eq!(wrapped.size().1, h + lines.len() as u32 * NOTE_FONT.1 + NOTE_PAD);
        let mut many = bare.clone();
        for k in 0..(NOTES_SHRINK + 1) {
            many.push_note(&format!("line {k}"), Color(200, 0, 0));
        }
        assert_eq!(many.size().1, h + (NOTES_SHRINK as u32 + 1) * NOTE_FONT_SMALL.1 + NOTE_PAD);
        // Drawn: the buffer has the size announced.
        assert_eq!(many.render_rgb().unwrap().len(), (many.size().0 * many.size().1 * 3) as usize);
    }

    #[test]
    fn a_new_row_pads_with_blank_cells() {
        let panel = Panel::new("p").with(Series::line("a", sine()));
        let mut fig = Figure::new(2).with(panel.clone());
        fig.new_row();
        assert_eq!(fig.panels().len(), 2);
        assert!(fig.panels()[1].is_blank() && !fig.panels()[0].is_blank());
        fig.new_row();
        assert_eq!(fig.panels().len(), 2, "a full row stays as it is");
        fig.push(panel);
        assert_eq!(fig.size().1, 2 * 400);
        // The blank cell stays white.
        let rgb = fig.render_rgb().unwrap();
        let (w, _) = fig.size();
        let right_top: Vec<&[u8]> = (0..400)
            .flat_map(|y| (560..w).map(move |x| (y * w + x) as usize))
            .map(|i| &rgb[3 * i..3 * i + 3])
            .collect();
        assert!(right_top.iter().all(|p| *p == [255, 255, 255]));
    }

    #[test]
    fn wrap_breaks_at_spaces_and_keeps_long_words() {
        let measure = |t: &str| t.chars().count() as f64;
        assert_eq!(wrap("aa bb cc", 5.0, &measure), ["aa bb", "  cc"]);
        assert_eq!(wrap("abcdefgh ij", 5.0, &measure), ["abcdefgh", "  ij"]);
        assert_eq!(wrap("short", 50.0, &measure), ["short"]);
    }

    /// A legend above the plot takes as many columns as fit, never more than its rows.
    #[test]
    fn legend_columns_fit_the_room() {
        let c = Columns::fitting(&[100, 80, 120], 1000);
        assert_eq!((c.count, c.width), (3, 120));
        assert_eq!(c.size(3), (2 * LEGEND_PAD + 3 * 120 + 2 * LEGEND_COLUMN_GAP, 2 * LEGEND_PAD + LEGEND_ROW));
        let c = Columns::fitting(&[100; 7], 2 * LEGEND_PAD + 2 * 100 + LEGEND_COLUMN_GAP);
        assert_eq!(c.count, 2);
        assert_eq!(c.size(7).1, 2 * LEGEND_PAD + 4 * LEGEND_ROW);
        assert_eq!(Columns::fitting(&[500], 100).count, 1);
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
