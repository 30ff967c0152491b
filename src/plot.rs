//! Figures of a trajectory: one panel per group of variables against time (or against
//! another variable), like the chapter's figures, as a PNG. The font is embedded
//! (DejaVu Sans), so drawing needs no system fonts.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::scenario::{PlotPanel, Trajectory};

const PANEL_WIDTH_PX: u32 = 1000;
const PANEL_HEIGHT_PX: u32 = 380;
const COLORS: [RGBColor; 6] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(148, 103, 189), RGBColor(255, 127, 14), RGBColor(23, 190, 207)];

static FONT: Once = Once::new();

pub(crate) fn register_font() {
    FONT.call_once(|| {
        // The only failure is a malformed font, which the embedded one is not.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// Display units a panel may ask for: (SI unit, display unit, factor from SI).
const DISPLAY_UNITS: [(&str, &str, f64); 3] = [("rad", "deg", 180.0 / std::f64::consts::PI), ("rad/s", "deg/s", 180.0 / std::f64::consts::PI), ("m", "km", 1e-3)];

/// The factor from a variable's SI unit to a display unit, and the unit to show.
fn display_scale(si_unit: &str, display: Option<&str>) -> Result<(f64, String), String> {
    match display {
        None => Ok((1.0, si_unit.to_string())),
        Some(d) if d == si_unit => Ok((1.0, si_unit.to_string())),
        Some(d) => DISPLAY_UNITS
            .iter()
            .find(|(si, shown, _)| *si == si_unit && *shown == d)
            .map(|(_, shown, factor)| (*factor, shown.to_string()))
            .ok_or_else(|| format!("cannot show a variable in {si_unit} as {d}")),
    }
}

/// The spacing of the ticks on an axis spanning `span`: the smallest 1, 2 or 5 times a
/// power of ten that gives at most about ten ticks.
fn tick_step(span: f64) -> f64 {
    let raw = (span / 10.0).abs().max(f64::MIN_POSITIVE);
    let power = 10f64.powf(raw.log10().floor());
    let mantissa = raw / power;
    let nice = if mantissa <= 1.0 { 1.0 } else if mantissa <= 2.0 { 2.0 } else if mantissa <= 5.0 { 5.0 } else { 10.0 };
    nice * power
}

/// A tick label for `value` on an axis spanning `lo..hi`: as many digits as the tick
/// spacing needs and no more, in exponent form for very small or large magnitudes,
/// so that a panel of 1e-5 rad/s or of a value that varies in its sixth digit reads.
fn tick_label(value: f64, lo: f64, hi: f64) -> String {
    let step = tick_step(hi - lo);
    let magnitude = lo.abs().max(hi.abs());
    if value.abs() < step * 1e-6 {
        return "0".to_string();
    }
    let step_digit = step.log10().floor();
    let decimals = (-step_digit).max(0.0) as usize;
    if magnitude < 1e6 && decimals <= 4 {
        format!("{value:.decimals$}")
    } else {
        // Mantissa digits: from the value's own exponent down to the step's.
        let digits = (value.abs().log10().floor() - step_digit).max(0.0) as usize;
        format!("{value:.digits$e}")
    }
}

/// One axis's values: a column of the trajectory in a display unit, with its label.
fn axis(trajectory: &Trajectory, name: &str, display: Option<&str>, rows: &[usize]) -> Result<(Vec<f64>, String), String> {
    let i = trajectory.column_index(name).ok_or_else(|| format!("no variable {name} in the trajectory"))?;
    let (scale, unit) = display_scale(&trajectory.columns[i].unit, display)?;
    Ok((rows.iter().map(|&k| trajectory.rows[k][i] * scale).collect(), unit))
}

/// The smallest and largest of `values`, padded by 5 % (and never empty).
fn padded_range<'a>(values: impl Iterator<Item = &'a f64>) -> Result<(f64, f64), String> {
    let (lo, hi) = values.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
    if !(lo.is_finite() && hi.is_finite()) {
        return Err("a plotted value is not finite".to_string());
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0));
    Ok((lo - pad, hi + pad))
}

/// The axis text "label (unit)", without the parentheses of a dimensionless unit.
fn axis_text(label: &str, unit: &str) -> String {
    if unit == crate::units::DIMENSIONLESS { label.to_string() } else { format!("{label} ({unit})") }
}

/// Draws `panels` of `trajectory` into a PNG at `path`; `title` heads the figure.
pub fn plot_png(path: &Path, title: &str, trajectory: &Trajectory, panels: &[PlotPanel]) -> Result<(), String> {
    register_font();
    if panels.is_empty() {
        return Err("the scenario names no variables to plot".to_string());
    }
    if trajectory.rows.is_empty() {
        return Err("the trajectory has no rows".to_string());
    }
    let time = trajectory.column("time").ok_or("the trajectory has no time column")?;
    let height = PANEL_HEIGHT_PX * panels.len() as u32 + 40;
    let root = BitMapBackend::new(path, (PANEL_WIDTH_PX, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len(), 1));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let [start, end] = panel.time_range.unwrap_or([time[0], time[time.len() - 1]]);
        let rows: Vec<usize> = (0..time.len()).filter(|&k| time[k] >= start && time[k] <= end).collect();
        if rows.is_empty() {
            return Err(format!("no output time lies in the time range [{start}, {end}] s"));
        }
        let (xs, x_text) = match &panel.x {
            Some(name) => {
                let (xs, unit) = axis(trajectory, name, panel.x_unit.as_deref(), &rows)?;
                (xs, axis_text(panel.x_label.as_deref().unwrap_or(name), &unit))
            }
            None => (rows.iter().map(|&k| time[k]).collect(), "Time (s)".to_string()),
        };
        let mut series = Vec::new();
        let mut unit = String::new();
        for name in &panel.variables {
            let (ys, shown) = axis(trajectory, name, panel.unit.as_deref(), &rows)?;
            unit = shown;
            series.push((name.clone(), xs.iter().copied().zip(ys).collect::<Vec<_>>()));
        }
        let (x0, x1) = match &panel.x {
            Some(_) => padded_range(xs.iter())?,
            None => (xs[0], xs[xs.len() - 1].max(xs[0] + 1e-9)),
        };
        let (lo, hi) = padded_range(series.iter().flat_map(|(_, pts)| pts.iter().map(|p| &p.1)))?;
        let label = panel.label.clone().unwrap_or_else(|| panel.variables.join(", "));
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(100)
            .build_cartesian_2d(x0..x1, lo..hi)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(x_text)
            .y_desc(axis_text(&label, &unit))
            .y_label_formatter(&|v| tick_label(*v, lo, hi))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, (name, pts)) in series.into_iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn tick_labels_carry_the_digits_the_spacing_needs() {
        assert_eq!(tick_label(0.5, -1.0, 1.0), "0.5");
        assert_eq!(tick_label(300.0, -300.0, 600.0), "300");
        assert_eq!(tick_label(1.2e-5, -2e-5, 2e-5), "1.2e-5");
        assert_eq!(tick_label(0.0, -2e-5, 2e-5), "0");
        // A value that varies in its sixth digit keeps the digits that change.
        assert_eq!(tick_label(1.12598e-3, 1.12594e-3, 1.12602e-3), "1.12598e-3");
        assert_eq!(tick_label(0.08, -0.1, 0.11), "0.08");
        assert_eq!(tick_label(-0.004, -0.005, 0.004), "-0.004");
    }
}
