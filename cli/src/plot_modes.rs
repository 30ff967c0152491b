//! The eigenvalues of a modal analysis in the complex plane, each named mode
//! labelled, as a PNG (`attitude modes SCENARIO --plot FILE.png`).

use std::path::Path;

use plotters::prelude::*;

use crate::plot::{check_png_path, register_font, write_failed};
use attitude::analysis::modes::ModalAnalysis;

const SIZE_PX: (u32, u32) = (900, 700);

/// Draws the eigenvalues of `analysis` into a PNG at `path`.
pub fn plot_eigenvalues(path: &Path, title: &str, analysis: &ModalAnalysis) -> Result<(), String> {
    register_font();
    check_png_path(path)?;
    let points = &analysis.eigenvalues;
    let extent = |f: fn(&(f64, f64)) -> f64| {
        points
            .iter()
            .map(f)
            .fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)))
    };
    let (re_lo, re_hi) = extent(|p| p.0);
    let (im_lo, im_hi) = extent(|p| p.1);
    // Square-ish limits with a margin, never empty, the origin always in view.
    let span = (re_hi - re_lo).max(im_hi - im_lo).max(1e-12);
    let pad = 0.15 * span;
    let x = (re_lo - pad)..(re_hi + pad);
    let y = (im_lo - pad)..(im_hi + pad);
    let root = BitMapBackend::new(path, SIZE_PX).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("Real part (1/s)")
        .y_desc("Imaginary part (rad/s)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    let axis = BLACK.mix(0.6);
    chart
        .draw_series(LineSeries::new([(x.start, 0.0), (x.end, 0.0)], axis))
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(LineSeries::new([(0.0, y.start), (0.0, y.end)], axis))
        .map_err(|e| e.to_string())?;
    let unstable = RGBColor(214, 39, 40);
    let stable = RGBColor(31, 119, 180);
    chart
        .draw_series(points.iter().map(|&(re, im)| {
            let color = if re > 0.0 { unstable } else { stable };
            Cross::new((re, im), 7, color.stroke_width(3))
        }))
        .map_err(|e| e.to_string())?;
    // Labels beside their points; a label that would overlap one already placed
    // (modes clustered near the origin) moves down a line, with a leader to its point.
    let line = 0.045 * (y.end - y.start);
    let mut placed: Vec<(f64, f64)> = Vec::new();
    for mode in analysis.modes.iter() {
        let Some(name) = mode.name else { continue };
        let anchor = (mode.re + 0.02 * span, mode.im + 0.01 * span);
        let mut at = anchor;
        while placed
            .iter()
            .any(|p| (p.1 - at.1).abs() < line && (p.0 - at.0).abs() < 0.25 * (x.end - x.start))
        {
            at.1 -= line;
        }
        placed.push(at);
        if at != anchor {
            chart
                .draw_series(LineSeries::new([(mode.re, mode.im), at], BLACK.mix(0.4)))
                .map_err(|e| e.to_string())?;
        }
        chart
            .draw_series(std::iter::once(Text::new(
                name.to_string(),
                at,
                ("sans-serif", 16).into_font(),
            )))
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| write_failed(path, e))?;
    Ok(())
}
