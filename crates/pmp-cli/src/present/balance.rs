//! The balance panel of `gesture.png`, for a body with a balance task: the ground seen from
//! above, with the support polygon, the path of the whole body's centre of mass projected on it
//! and the path of its zero-moment point (cart–table model). The centre of mass stays inside by
//! the task's margin (the dashed outline); a zero-moment point that leaves the polygon is a robot rolling over its
//! feet.

use pmp_chain::Model;
use pmp_field::BalanceField;
use pmp_synergy::{Record, centre_of_mass_path, zero_moment_point};
use pmp_viz::{Color, GREY, Panel, Series, Style};

const COM: Color = Color(31, 119, 180);
const ZMP: Color = Color(255, 127, 14);

/// Body `b` (`name`) of `record` over the ground of `support`, or `None` if the record is too
/// short or the model gives no centre of mass.
pub fn balance_panel(record: &Record, b: usize, name: &str, model: &Model, support: &BalanceField) -> Option<Panel> {
    let path = centre_of_mass_path(record, b, model).ok()?;
    let mut polygon: Vec<(f64, f64)> = support.polygon().iter().map(|v| (v.x, v.y)).collect();
    polygon.push(*polygon.first()?);
    let com: Vec<(f64, f64)> = path.iter().map(|(c, _)| (c.x, c.y)).collect();
    let zmp: Vec<(f64, f64)> = path
        .iter()
        .map(|(c, a)| {
            let p = zero_moment_point(c, a);
            (p.x, p.y)
        })
        .collect();
    let mut kept: Vec<(f64, f64)> = support.kept_polygon().iter().map(|v| (v.x, v.y)).collect();
    kept.extend(kept.first().copied());
    let ends = vec![*com.first()?, *com.last()?];
    let title = format!("balance of {name}, seen from above");
    let panel = Panel::new(&title)
        .x_label("x (m, base frame)")
        .y_label("y (m)")
        .with(Series::line("support polygon", polygon).color(GREY))
        .with(Series::dashed("less the margin", kept).color(GREY))
        .with(Series::line("zero-moment point", zmp).color(ZMP).style(Style::Line(1)))
        .with(Series::line("centre of mass", com).color(COM))
        .with(Series::markers("", ends).color(COM));
    Some(panel.equal_aspect())
}
