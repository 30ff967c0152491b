//! The campaign's figures, PNG with an embedded font: a histogram of each metric
//! with its requirements' bounds, the percentile envelopes of chosen variables over
//! time, and each metric against its most influential factors.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::observe::envelope_steps;
use crate::record::RunRecord;
use crate::spec::Campaign;
use crate::stats::percentile;
use crate::summary::Summary;

const BLUE: RGBColor = RGBColor(31, 119, 180);
const RED: RGBColor = RGBColor(214, 39, 40);
const BINS: usize = 40;
/// The factors drawn against each metric, the most influential first.
const INFLUENCE_PANELS: usize = 6;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The only failure is a malformed font, which the embedded one is not.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// [lo, hi] of finite `values`, padded by 5 % and never empty; None for no value.
fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo > hi {
        return None;
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0));
    Some((lo - pad, hi + pad))
}

/// Draws every figure of `records` (sorted by run) into `dir`; returns their paths.
pub fn draw_all(c: &Campaign, records: &[RunRecord], summary: &Summary, dir: &Path) -> Result<Vec<PathBuf>, String> {
    register_font();
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut written = Vec::new();
    for m in 0..c.metrics.len() {
        let path = dir.join(format!("histogram_{}.png", c.metrics[m].name));
        if histogram(c, records, m, &path)? {
            written.push(path);
        }
        let path = dir.join(format!("influence_{}.png", c.metrics[m].name));
        if influence(c, records, summary, m, &path)? {
            written.push(path);
        }
    }
    for (v, name) in c.output.envelopes.iter().enumerate() {
        let path = dir.join(format!("envelope_{name}.png"));
        if envelope(c, records, v, &path)? {
            written.push(path);
        }
    }
    Ok(written)
}

/// The histogram of metric `m` with its requirements' bounds; false when no run
/// gives it a finite value.
fn histogram(c: &Campaign, records: &[RunRecord], m: usize, path: &Path) -> Result<bool, String> {
    let metric = &c.metrics[m];
    let values: Vec<f64> = records.iter().map(|r| r.metrics[m]).filter(|v| v.is_finite()).collect();
    let bounds: Vec<f64> = c
        .requirements
        .iter()
        .filter(|q| q.metric == m)
        .flat_map(|q| q.min.into_iter().chain(q.max))
        .filter(|b| b.is_finite())
        .collect();
    let Some((lo, hi)) = range(values.iter().chain(&bounds).copied()) else {
        return Ok(false);
    };
    let width = (hi - lo) / BINS as f64;
    let mut counts = [0u32; BINS];
    for v in &values {
        counts[(((v - lo) / width) as usize).min(BINS - 1)] += 1;
    }
    let top = f64::from(*counts.iter().max().unwrap_or(&1)).max(1.0) * 1.1;
    let not_finite = records.iter().filter(|r| !r.metrics[m].is_finite()).count();
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let title = format!(
        "{}: {} of {} ({} runs{})",
        c.name,
        metric.kind.word(),
        metric.variable,
        values.len(),
        if not_finite > 0 {
            format!(", {not_finite} not finite")
        } else {
            String::new()
        }
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(lo..hi, 0.0..top)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(metric.name.as_str())
        .y_desc("runs")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(counts.iter().enumerate().map(|(k, &n)| {
            let x0 = lo + k as f64 * width;
            Rectangle::new([(x0, 0.0), (x0 + width, f64::from(n))], BLUE.mix(0.7).filled())
        }))
        .map_err(err)?;
    for b in bounds {
        chart
            .draw_series(LineSeries::new([(b, 0.0), (b, top)], RED.stroke_width(3)))
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(true)
}

/// Percentile bands (1-99, 5-95) and the median of envelope variable `v` over the
/// runs that recorded it; false when none did.
fn envelope(c: &Campaign, records: &[RunRecord], v: usize, path: &Path) -> Result<bool, String> {
    let steps = envelope_steps(c);
    let n_vars = c.plan.envelopes.len();
    let with: Vec<&RunRecord> = records.iter().filter(|r| !r.envelope.is_empty()).collect();
    if with.is_empty() {
        return Ok(false);
    }
    let bands: Vec<[f64; 6]> = steps
        .iter()
        .enumerate()
        .map(|(j, &k)| {
            let mut at: Vec<f64> = with
                .iter()
                .map(|r| r.envelope[j * n_vars + v])
                .filter(|x| x.is_finite())
                .collect();
            at.sort_by(f64::total_cmp);
            let p = |q| percentile(&at, q);
            [c.time_of(k), p(0.01), p(0.05), p(0.5), p(0.95), p(0.99)]
        })
        .collect();
    let Some((lo, hi)) = range(bands.iter().flat_map(|b| b[1..].iter().copied())) else {
        return Ok(false);
    };
    let root = BitMapBackend::new(path, (900, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let name = &c.output.envelopes[v];
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "{}: {name}, percentiles 1-99, 5-95 and median of {} runs",
                c.name,
                with.len()
            ),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..c.scenario.stop_time, lo..hi)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("Time (s)")
        .y_desc(name.as_str())
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    for (low, high, alpha) in [(1, 5, 0.2), (2, 4, 0.4)] {
        let upper = bands.iter().map(|b| (b[0], b[high]));
        let lower = bands.iter().rev().map(|b| (b[0], b[low]));
        let outline: Vec<(f64, f64)> = upper.chain(lower).filter(|p| p.1.is_finite()).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(outline, BLUE.mix(alpha).filled())))
            .map_err(err)?;
    }
    chart
        .draw_series(LineSeries::new(
            bands.iter().map(|b| (b[0], b[3])).filter(|p| p.1.is_finite()),
            BLUE.stroke_width(2),
        ))
        .map_err(err)?;
    root.present().map_err(err)?;
    Ok(true)
}

/// Metric `m` against its most influential factors, one panel each, titled with
/// Spearman's rho; false when it has no factor or no finite value.
fn influence(c: &Campaign, records: &[RunRecord], summary: &Summary, m: usize, path: &Path) -> Result<bool, String> {
    let ranked: Vec<&(String, f64)> = summary.metrics[m]
        .influence
        .iter()
        .filter(|(_, rho)| !rho.is_nan())
        .take(INFLUENCE_PANELS)
        .collect();
    let ys: Vec<f64> = records.iter().map(|r| r.metrics[m]).collect();
    let Some((y0, y1)) = range(ys.iter().copied()) else {
        return Ok(false);
    };
    if ranked.is_empty() {
        return Ok(false);
    }
    let cols = ranked.len().min(3);
    let rows = ranked.len().div_ceil(cols);
    let root = BitMapBackend::new(path, (380 * cols as u32, 320 * rows as u32 + 40)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let root = root
        .titled(
            &format!("{}: {} against its most influential factors", c.name, c.metrics[m].name),
            ("sans-serif", 20),
        )
        .map_err(err)?;
    for (area, (name, rho)) in root.split_evenly((rows, cols)).iter().zip(&ranked) {
        let i = c
            .plan
            .columns
            .iter()
            .position(|n| n == name)
            .expect("a factor is a column");
        let points: Vec<(f64, f64)> = records
            .iter()
            .map(|r| (r.values[i], r.metrics[m]))
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        let Some((x0, x1)) = range(points.iter().map(|p| p.0)) else {
            continue;
        };
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{name} (rho {rho:+.2})"), ("sans-serif", 15))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(points.iter().map(|p| Circle::new(*p, 2, BLUE.mix(0.5).filled())))
            .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(true)
}
