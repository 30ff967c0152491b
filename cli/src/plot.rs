//! Figures of a trajectory: one panel per group of variables against time (or against
//! another variable), like the chapter's figures, as a PNG. The font is embedded
//! (DejaVu Sans), so drawing needs no system fonts.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

use attitude::format::Short;
use attitude::scenario::{MAX_PANELS, PlotPanel, Trajectory, display_scale};

const PANEL_WIDTH_PX: u32 = 1000;
const PANEL_HEIGHT_PX: u32 = 380;
const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

static FONT: Once = Once::new();

pub(crate) fn register_font() {
    FONT.call_once(|| {
        // The only failure is a malformed font, which the embedded one is not.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// One axis's values: a column of the trajectory in a display unit, with its label.
fn axis(
    trajectory: &Trajectory,
    name: &str,
    display: Option<&str>,
    rows: &[usize],
) -> Result<(Vec<f64>, String), String> {
    let i = trajectory
        .column_index(name)
        .ok_or_else(|| format!("no variable {name} in the trajectory"))?;
    let (scale, unit) = display_scale(&trajectory.columns[i].unit, display)?;
    Ok((rows.iter().map(|&k| trajectory.rows[k][i] * scale).collect(), unit))
}

/// The smallest and largest of `values`, padded by 5 % (and never empty): refused for
/// no values, a value that is not finite, or a span beyond what f64 can draw (a
/// reversed or infinite range sends the tick search into an endless loop).
fn padded_range<'a>(values: impl Iterator<Item = &'a f64>) -> Result<(f64, f64), String> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(*v), hi.max(*v))
    });
    if lo > hi {
        return Err("a panel has nothing to draw".to_string());
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return Err("a plotted value is not finite".to_string());
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0));
    let (lo, hi) = (lo - pad, hi + pad);
    if !(lo.is_finite() && hi.is_finite() && (hi - lo).is_finite()) {
        return Err(format!(
            "the values of a panel span {} to {}, more than a figure can draw",
            Short(lo + pad),
            Short(hi - pad)
        ));
    }
    Ok((lo, hi))
}

/// The axis text "label (unit)", without the parentheses of a dimensionless unit.
fn axis_text(label: &str, unit: &str) -> String {
    if unit == attitude::units::DIMENSIONLESS {
        label.to_string()
    } else {
        format!("{label} ({unit})")
    }
}

/// (v - v(0)) / |v(0)| of a panel's values: how much a variable changed from the start.
fn relative_change(name: &str, values: Vec<f64>) -> Result<Vec<f64>, String> {
    let start = values[0];
    if start == 0.0 || !start.is_finite() {
        return Err(format!(
            "{name} starts at {}, so its relative change cannot be drawn",
            Short(start)
        ));
    }
    Ok(values.iter().map(|v| (v - start) / start.abs()).collect())
}

/// Whether a figure can be written at `path`: a `.png` file name in a directory that
/// exists. Checked before a run, so that a mistyped path is said at once in a sentence
/// rather than after the whole run in the image library's words.
pub fn check_png_path(path: &Path) -> Result<(), String> {
    let shown = path.display();
    if path.is_dir() {
        return Err(format!(
            "cannot draw into {shown}: it is a directory; give a file name ending in .png"
        ));
    }
    let is_png = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !is_png {
        return Err(format!(
            "cannot draw into {shown}: figures are PNG images, so the name must end in .png"
        ));
    }
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !parent.is_dir() {
        return Err(format!(
            "cannot draw into {shown}: the directory {} does not exist",
            parent.display()
        ));
    }
    Ok(())
}

/// The sentence for a figure that could not be written to `path` after the checks
/// passed (a full disk, a permission): the image library's error, named as such.
pub(crate) fn write_failed(path: &Path, e: impl std::fmt::Display) -> String {
    format!("cannot write the figure {}: {e}", path.display())
}

/// Draws `panels` of `trajectory` into a PNG at `path`; `title` heads the figure.
pub fn plot_png(path: &Path, title: &str, trajectory: &Trajectory, panels: &[PlotPanel]) -> Result<(), String> {
    register_font();
    check_png_path(path)?;
    if panels.is_empty() {
        return Err("the scenario names no variables to plot".to_string());
    }
    if panels.len() > MAX_PANELS {
        return Err(format!(
            "a figure holds at most {MAX_PANELS} panels but the scenario has {}",
            panels.len()
        ));
    }
    if let Some(k) = panels.iter().position(|p| p.variables.is_empty()) {
        return Err(format!("plot panel {} names no variables", k + 1));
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
        let rows: Vec<usize> = (0..time.len())
            .filter(|&k| time[k] >= start && time[k] <= end)
            .collect();
        if rows.is_empty() {
            return Err(format!(
                "no output time lies in the time range [{}, {}] s",
                Short(start),
                Short(end)
            ));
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
            let ys = if panel.relative { relative_change(name, ys)? } else { ys };
            unit = if panel.relative {
                attitude::units::DIMENSIONLESS.to_string()
            } else {
                shown
            };
            series.push((name.clone(), xs.iter().copied().zip(ys).collect::<Vec<_>>()));
        }
        let (x0, x1) = match &panel.x {
            Some(_) => padded_range(xs.iter())?,
            None => (xs[0], xs[xs.len() - 1].max(xs[0] + 1e-9)),
        };
        let (lo, hi) = padded_range(series.iter().flat_map(|(_, pts)| pts.iter().map(|p| &p.1)))?;
        let mut label = panel.label.clone().unwrap_or_else(|| panel.variables.join(", "));
        if panel.relative {
            label.push_str(", change relative to the start");
        }
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(110)
            .build_cartesian_2d(x0..x1, lo..hi)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(x_text)
            .y_label_formatter(&|v| tick_label(*v, lo, hi))
            .y_desc(axis_text(&label, &unit))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, (name, pts)) in series.into_iter().enumerate() {
            let color = COLORS[k % COLORS.len()];
            let pixels: Vec<(i32, i32)> = pts.iter().map(|p| chart.backend_coord(p)).collect();
            let runs = smooth_runs(&pixels);
            for (r, run) in runs.iter().enumerate() {
                let drawn = chart
                    .draw_series(LineSeries::new(pts[run.clone()].iter().copied(), color.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
                if r == 0 {
                    drawn
                        .label(name.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
                }
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| write_failed(path, e))?;
    Ok(())
}

/// A y tick label with as many digits as ticks about a tenth of `lo..hi` apart need
/// (more if the tick itself has them), in scientific notation for very small or very
/// large values, so that a panel of relative changes near 1e-5 does not read "-0.0" on
/// every tick.
fn tick_label(v: f64, lo: f64, hi: f64) -> String {
    let step = ((hi - lo) / 10.0).abs().max(f64::MIN_POSITIVE);
    if v.abs() <= 1e-6 * step {
        return "0".to_string();
    }
    let magnitude = lo.abs().max(hi.abs());
    let scientific = magnitude > 0.0 && !(1e-3..1e6).contains(&magnitude);
    let first = if scientific {
        magnitude.log10().floor() - step.log10().floor()
    } else {
        -step.log10().floor()
    };
    let label = |digits: usize| {
        if scientific {
            format!("{v:.digits$e}")
        } else {
            format!("{v:.digits$}")
        }
    };
    let first = first.clamp(0.0, 12.0) as usize;
    (first..=12)
        .map(label)
        .find(|s| s.parse::<f64>().is_ok_and(|p| (p - v).abs() <= 1e-6 * step))
        .unwrap_or_else(|| label(12))
}

/// Index ranges of a polyline (in pixels) that turn by at most 90 degrees at every
/// vertex, overlapping by one point. A line wider than one pixel is drawn as a
/// polygon with mitred joins, and a sharper turn (a fast oscillation sampled a few
/// times per pixel) would mitre into a spike far outside the panel.
fn smooth_runs(pixels: &[(i32, i32)]) -> Vec<std::ops::Range<usize>> {
    let mut runs = Vec::new();
    let mut start = 0;
    let mut previous: Option<(i64, i64)> = None;
    for i in 1..pixels.len() {
        let step = (
            i64::from(pixels[i].0 - pixels[i - 1].0),
            i64::from(pixels[i].1 - pixels[i - 1].1),
        );
        if step == (0, 0) {
            continue;
        }
        if let Some(p) = previous
            && p.0 * step.0 + p.1 * step.1 < 0
        {
            runs.push(start..i);
            start = i - 1;
        }
        previous = Some(step);
    }
    runs.push(start..pixels.len());
    runs
}

#[cfg(test)]
mod tests {
    use super::{smooth_runs, tick_label};

    #[test]
    fn tick_labels_show_the_digits_the_range_needs() {
        assert_eq!(tick_label(15126.2, 15126.05, 15126.25), "15126.20");
        assert_eq!(tick_label(-1.2e-5, -1.4e-5, 1e-6), "-1.2e-5");
        assert_eq!(tick_label(40.0, 0.0, 45.0), "40");
        assert_eq!(tick_label(0.25, 0.0, 0.5), "0.25");
        assert_eq!(tick_label(2.5, 0.0, 25.0), "2.5");
        assert_eq!(tick_label(3.4e-21, -1.4e-5, 1e-6), "0");
    }

    #[test]
    fn a_polyline_breaks_where_it_turns_back() {
        // Right, right, then back left: two runs sharing the turning point.
        assert_eq!(smooth_runs(&[(0, 0), (5, 0), (10, 1), (4, 1)]), vec![0..3, 2..4]);
        // A right-angle turn and repeated points do not break it.
        assert_eq!(smooth_runs(&[(0, 0), (5, 0), (5, 0), (5, 5)]), vec![0..4]);
        assert_eq!(smooth_runs(&[(0, 0)]), vec![0..1]);
    }
}
