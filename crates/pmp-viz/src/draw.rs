//! Drawing one panel: its layout, axis ranges, series, and the legend in its place (a corner
//! free of data, or above the plot in columns).

use plotters::style::text_anchor::{HPos, Pos, VPos};

// The vocabulary and plotters' names, as the crate root imports them.
use super::*;

pub(crate) type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A panel's layout (px): margins round it, the label areas, the caption's font size.
pub(crate) const MARGIN: u32 = 10;
pub(crate) const MARGIN_RIGHT: u32 = 18;
pub(crate) const X_LABEL_AREA: u32 = 42;
pub(crate) const Y_LABEL_AREA: u32 = 70;
pub(crate) const CAPTION_FONT: u32 = 18;
/// A legend's layout (px): font size, padding inside the box, row height, the sample glyph's
/// width and the gap after it, the space between columns, the inset from the plot's edges.
pub(crate) const LEGEND_FONT: u32 = 13;
pub(crate) const LEGEND_PAD: u32 = 6;
pub(crate) const LEGEND_ROW: u32 = 17;
pub(crate) const LEGEND_GLYPH: u32 = 22;
pub(crate) const LEGEND_GAP: u32 = 6;
pub(crate) const LEGEND_COLUMN_GAP: u32 = 16;
pub(crate) const LEGEND_INSET: u32 = 8;

/// One legend row.
pub(crate) struct Entry<'a> {
    pub(crate) label: &'a str,
    pub(crate) style: Style,
    pub(crate) color: RGBColor,
}

/// The series' colour as drawn: its own, else the palette's by its index.
pub(crate) fn series_color(s: &Series, i: usize) -> RGBColor {
    rgb(s.color.unwrap_or(PALETTE[i % PALETTE.len()]))
}

/// The legend's rows: every labelled series with something to draw, in order.
pub(crate) fn legend_entries(panel: &Panel) -> Vec<Entry<'_>> {
    panel
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| s.points.iter().any(|p| panel.usable(p)))
        .filter_map(|(i, s)| s.label.as_deref().map(|label| Entry { label, style: s.style, color: series_color(s, i) }))
        .collect()
}

/// The width of each legend row (px): glyph, gap, label.
pub(crate) fn entry_widths<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[Entry]) -> Vec<u32> {
    let font = (FONT, LEGEND_FONT).into_text_style(area);
    entries
        .iter()
        .map(|e| {
            let text = area
                .estimate_text_size(e.label, &font)
                .map_or(LEGEND_FONT * e.label.chars().count() as u32 * 6 / 10, |s| s.0);
            LEGEND_GLYPH + LEGEND_GAP + text
        })
        .collect()
}

/// A legend's columns: how many, each one's width (px).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Columns {
    pub(crate) count: usize,
    pub(crate) width: u32,
}

impl Columns {
    /// As many columns of the widest row as fit `room` px (at least one, at most one a row).
    pub(crate) fn fitting(widths: &[u32], room: u32) -> Self {
        let width = widths.iter().copied().max().unwrap_or(0);
        let fit = (room.saturating_sub(2 * LEGEND_PAD) + LEGEND_COLUMN_GAP) / (width + LEGEND_COLUMN_GAP).max(1);
        Self { count: (fit as usize).clamp(1, widths.len().max(1)), width }
    }

    /// The box's size (px) for `rows` entries.
    pub(crate) fn size(&self, entries: usize) -> (u32, u32) {
        let rows = entries.div_ceil(self.count) as u32;
        let count = self.count as u32;
        (2 * LEGEND_PAD + count * self.width + (count - 1) * LEGEND_COLUMN_GAP, 2 * LEGEND_PAD + rows * LEGEND_ROW)
    }
}

/// The axis ranges for a plotting area of `plot` px: the caller's, else the data's padded;
/// with equal aspect, the range with fewer units per pixel widened about its centre.
pub(crate) fn ranges(panel: &Panel, plot: (f64, f64)) -> ((f64, f64), (f64, f64)) {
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
    let (plot_w, plot_h) = (plot.0.max(1.0), plot.1.max(1.0));
    if panel.equal_aspect && !panel.log.0 && !panel.log.1 {
        let (sx, sy) = ((x.1 - x.0) / plot_w, (y.1 - y.0) / plot_h);
        if sx < sy {
            let c = 0.5 * (x.0 + x.1);
            x = (c - 0.5 * sy * plot_w, c + 0.5 * sy * plot_w);
        } else {
            let c = 0.5 * (y.0 + y.1);
            y = (c - 0.5 * sx * plot_h, c + 0.5 * sx * plot_h);
        }
    }
    (x, y)
}

/// The series' points in pixels of a plotting area of `plot` px (from its upper left, y
/// down), lines filled in every few pixels: what a legend must not cover.
pub(crate) fn pixel_points(panel: &Panel, (x, y): ((f64, f64), (f64, f64)), plot: (f64, f64)) -> Vec<(f64, f64)> {
    let scale = |v: f64, (lo, hi): (f64, f64), log: bool| {
        if log { (v.log10() - lo.log10()) / (hi.log10() - lo.log10()) } else { (v - lo) / (hi - lo) }
    };
    let to_px = |p: &(f64, f64)| (scale(p.0, x, panel.log.0) * plot.0, (1.0 - scale(p.1, y, panel.log.1)) * plot.1);
    let mut out = Vec::new();
    for s in &panel.series {
        let mut last: Option<(f64, f64)> = None;
        for p in &s.points {
            if !panel.usable(p) {
                last = None;
                continue;
            }
            let q = to_px(p);
            if let (Some(a), Style::Line(_) | Style::Dashed(_)) = (last, s.style) {
                let steps = ((q.0 - a.0).hypot(q.1 - a.1) / 3.0).ceil().min(10_000.0) as usize;
                out.extend((1..steps).map(|k| {
                    let f = k as f64 / steps as f64;
                    (a.0 + f * (q.0 - a.0), a.1 + f * (q.1 - a.1))
                }));
            }
            out.push(q);
            last = Some(q);
        }
    }
    out
}

pub(crate) fn draw_panel<DB: DrawingBackend>(panel: &Panel, area: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
    if panel.blank {
        return Ok(());
    }
    let (w, h) = area.dim_in_pixel();
    let caption_style = (FONT, CAPTION_FONT).into_text_style(area);
    let caption = area.estimate_text_size(&panel.title, &caption_style).map_or(CAPTION_FONT, |s| s.1);
    // `titled` pads the caption by up to 5 px above and below.
    let caption_h = caption + 2 * (caption / 2).min(5);
    // The plotting area's size under a legend strip `strip` px high.
    let plot_for = |strip: u32| {
        let plot_w = w.saturating_sub(MARGIN + MARGIN_RIGHT + Y_LABEL_AREA);
        let plot_h = h.saturating_sub(2 * MARGIN + caption_h + X_LABEL_AREA + strip);
        (f64::from(plot_w), f64::from(plot_h))
    };
    let entries = if panel.legend == Legend::Hidden { Vec::new() } else { legend_entries(panel) };
    let widths = entry_widths(area, &entries);
    let single = Columns { count: 1, width: widths.iter().copied().max().unwrap_or(0) };
    let mut range = ranges(panel, plot_for(0));
    // Auto: a corner free of data, else above the plot.
    let placement = match panel.legend {
        _ if entries.is_empty() => Legend::Hidden,
        Legend::Auto => {
            let (plot, size) = (plot_for(0), single.size(entries.len()));
            let points = pixel_points(panel, range, plot);
            // Inflated by the widest stroke or marker, which reaches past its points.
            let covered = (f64::from(size.0) + 12.0, f64::from(size.1) + 12.0);
            legend_corner(plot, covered, f64::from(LEGEND_INSET) - 6.0, &points).unwrap_or(Legend::Above)
        }
        other => other,
    };
    let columns = if placement == Legend::Above { Columns::fitting(&widths, plot_for(0).0 as u32) } else { single };
    let size = columns.size(entries.len());
    let strip = if placement == Legend::Above { size.1 } else { 0 };
    if strip > 0 {
        range = ranges(panel, plot_for(strip));
    }
    let (x, y) = range;
    let (plot_w, plot_h) = plot_for(strip);
    // About one tick label per 50 px across and 30 px up: fewer than plotters' ten on a narrow
    // axis, where they would run into each other.
    let (x_ticks, y_ticks) = (((plot_w / 50.0) as usize).clamp(2, 10), ((plot_h / 30.0) as usize).clamp(2, 10));
    // The caption, the legend strip (if any), then the chart.
    let rest = area.margin(MARGIN, 0, 0, 0).titled(&panel.title, caption_style)?;
    let chart_area = if strip > 0 { rest.split_vertically(strip).1 } else { rest };
    let mut builder = ChartBuilder::on(&chart_area);
    builder
        .margin(MARGIN)
        .margin_top(0)
        .margin_right(MARGIN_RIGHT)
        .x_label_area_size(X_LABEL_AREA)
        .y_label_area_size(Y_LABEL_AREA);
    let plot = match panel.log {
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
            draw_series(panel, &mut chart)?;
            chart.plotting_area().get_pixel_range()
        }
        (false, true) => {
            let mut chart = builder.build_cartesian_2d(x.0..x.1, (y.0..y.1).log_scale())?;
            chart
                .configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .x_labels(x_ticks)
                .x_desc(&panel.x_label)
                .y_desc(&panel.y_label)
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 15))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()?;
            draw_series(panel, &mut chart)?;
            chart.plotting_area().get_pixel_range()
        }
        _ => {
            let mut chart = builder.build_cartesian_2d(x.0..x.1, y.0..y.1)?;
            chart
                .configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(BLACK.mix(0.08))
                .x_labels(x_ticks)
                .y_labels(y_ticks)
                .x_desc(&panel.x_label)
                .y_desc(&panel.y_label)
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 15))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()?;
            draw_series(panel, &mut chart)?;
            chart.plotting_area().get_pixel_range()
        }
    };
    // The plotting area in the cell's pixels.
    let base = area.get_base_pixel();
    let (px, py) = ((plot.0.start - base.0, plot.0.end - base.0), (plot.1.start - base.1, plot.1.end - base.1));
    let (bw, bh, i) = (size.0 as i32, size.1 as i32, LEGEND_INSET as i32);
    let at = match placement {
        Legend::Hidden | Legend::Auto => return Ok(()),
        Legend::UpperRight => (px.1 - i - bw, py.0 + i),
        Legend::UpperLeft => (px.0 + i, py.0 + i),
        Legend::LowerRight => (px.1 - i - bw, py.1 - i - bh),
        Legend::LowerLeft => (px.0 + i, py.1 - i - bh),
        // Level with the plot's left edge, the glyphs' padding out of the frame.
        Legend::Above => (px.0 - LEGEND_PAD as i32, py.0 - bh),
    };
    draw_legend(area, at, size, columns, &entries, placement != Legend::Above)
}

/// The legend with its upper left corner at `at` (cell px), `size` px, its rows filled left
/// to right in `columns`: a sample of each series' style and its label, in a framed white box
/// if `framed` (over the plot).
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    (w, h): (u32, u32),
    columns: Columns,
    entries: &[Entry],
    framed: bool,
) -> DrawResult<DB> {
    let (x0, y0) = at;
    if framed {
        let corner = (x0 + w as i32, y0 + h as i32);
        // Translucent as plotters drew it: a corner the caller chose may lie over data.
        area.draw(&Rectangle::new([at, corner], WHITE.mix(0.85).filled()))?;
        area.draw(&Rectangle::new([at, corner], BLACK.mix(0.3).stroke_width(1)))?;
    }
    let pad = LEGEND_PAD as i32;
    let font = (FONT, LEGEND_FONT).into_text_style(area).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, e) in entries.iter().enumerate() {
        let (row, column) = ((k / columns.count) as i32, (k % columns.count) as i32);
        let left = x0 + pad + column * (columns.width + LEGEND_COLUMN_GAP) as i32;
        let (gx, gy) = (left, y0 + pad + row * LEGEND_ROW as i32 + LEGEND_ROW as i32 / 2);
        let g = LEGEND_GLYPH as i32;
        match e.style {
            Style::Markers(_) => area.draw(&Circle::new((gx + g / 2, gy), 4, e.color.filled()))?,
            Style::Crosses(_) => area.draw(&Cross::new((gx + g / 2, gy), 5, e.color.stroke_width(2)))?,
            Style::Line(_) => area.draw(&PathElement::new(vec![(gx, gy), (gx + g, gy)], e.color.stroke_width(2)))?,
            Style::Dashed(_) => {
                for d in [0, 9, 18] {
                    let dash = vec![(gx + d, gy), (gx + (d + 5).min(g), gy)];
                    area.draw(&PathElement::new(dash, e.color.stroke_width(2)))?;
                }
            }
        }
        area.draw(&Text::new(e.label, (gx + g + LEGEND_GAP as i32, gy), font.clone()))?;
    }
    Ok(())
}

/// A tick label without float noise ("0.30000000000000004" → "0.3").
pub(crate) fn tick(v: f64) -> String {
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

pub(crate) fn draw_series<'c, DB, X, Y>(
    panel: &Panel,
    chart: &mut ChartContext<'c, DB, Cartesian2d<X, Y>>,
) -> DrawResult<DB>
where
    DB: DrawingBackend + 'c,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for (i, s) in panel.series.iter().enumerate() {
        let color = series_color(s, i);
        // Break lines at skipped points.
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for p in &s.points {
            if panel.usable(p) {
                runs.last_mut().expect("non-empty").push(*p);
            } else if !runs.last().expect("non-empty").is_empty() {
                runs.push(Vec::new());
            }
        }
        for run in runs.into_iter().filter(|r| !r.is_empty()) {
            match s.style {
                Style::Line(w) => chart.draw_series(LineSeries::new(run, color.stroke_width(w)))?,
                Style::Dashed(w) => chart.draw_series(DashedLineSeries::new(run, 8, 5, color.stroke_width(w)))?,
                Style::Markers(r) => chart.draw_series(run.into_iter().map(|p| Circle::new(p, r, color.filled())))?,
                Style::Crosses(r) => {
                    chart.draw_series(run.into_iter().map(|p| Cross::new(p, r, color.stroke_width(2))))?
                }
            };
        }
    }
    Ok(())
}
