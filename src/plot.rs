//! Figures of a trajectory: one panel per group of variables against time, like the
//! chapter's figures, as a PNG. The font is embedded (DejaVu Sans), so drawing needs
//! no system fonts.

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

/// The factor from a variable's SI unit to a display unit, and the label to show.
fn display_scale(si_unit: &str, display: Option<&str>) -> Result<(f64, String), String> {
    match (si_unit, display) {
        (u, None) => Ok((1.0, u.to_string())),
        ("rad", Some("deg")) | ("rad/s", Some("deg/s")) => Ok((1.0_f64.to_degrees(), display.unwrap_or_default().to_string())),
        (u, Some(d)) if u == d => Ok((1.0, u.to_string())),
        (u, Some(d)) => Err(format!("cannot show a variable in {u} as {d}")),
    }
}

/// Draws `panels` of `trajectory` into a PNG at `path`; `title` heads the figure.
pub fn plot_png(path: &Path, title: &str, trajectory: &Trajectory, panels: &[PlotPanel]) -> Result<(), String> {
    register_font();
    if panels.is_empty() {
        return Err("the scenario names no variables to plot".to_string());
    }
    let time = trajectory.column("time").ok_or("the trajectory has no time column")?;
    let height = PANEL_HEIGHT_PX * panels.len() as u32 + 40;
    let root = BitMapBackend::new(path, (PANEL_WIDTH_PX, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len(), 1));
    let (t0, t1) = (time[0], *time.last().unwrap_or(&1.0));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let mut series = Vec::new();
        let mut unit_label = String::new();
        for name in &panel.variables {
            let i = trajectory.column_index(name).ok_or_else(|| format!("no variable {name} in the trajectory"))?;
            let (scale, label) = display_scale(&trajectory.columns[i].unit, panel.unit.as_deref())?;
            unit_label = label;
            series.push((name.clone(), trajectory.rows.iter().map(|r| (r[0], r[i] * scale)).collect::<Vec<_>>()));
        }
        let (mut lo, mut hi) = series.iter().flat_map(|(_, pts)| pts.iter().map(|p| p.1)).fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if !(lo.is_finite() && hi.is_finite()) {
            return Err("a plotted value is not finite".to_string());
        }
        let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0));
        lo -= pad;
        hi += pad;
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, lo..hi)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("Time (s)")
            .y_desc(format!("({unit_label})"))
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
