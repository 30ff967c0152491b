//! CSV in the FMI cross-check form: comma separated, quoted header, time first,
//! C-format numbers that read back to the same bits.

use std::io::{self, Write};

use attitude::scenario::Trajectory;

/// Formats a number so that it parses back to the same `f64` and reads as C: plain
/// decimals for ordinary magnitudes, exponent form for very small or large ones.
pub fn format_number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{v:?}")
    } else {
        format!("{v:e}")
    }
}

/// Writes a trajectory as CSV.
pub fn write_csv<W: Write>(out: &mut W, trajectory: &Trajectory) -> io::Result<()> {
    let header: Vec<String> = trajectory.columns.iter().map(|c| format!("\"{}\"", c.name)).collect();
    writeln!(out, "{}", header.join(","))?;
    let mut line = String::new();
    for row in &trajectory.rows {
        line.clear();
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            line.push_str(&format_number(*v));
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// Reads a CSV written by [`write_csv`] (or FMPy): header names and numeric rows.
pub fn read_csv(text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().ok_or("the CSV is empty")?;
    let names: Vec<String> = header
        .split(',')
        .map(|h| h.trim().trim_matches('"').to_string())
        .collect();
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        let row: Result<Vec<f64>, _> = line.split(',').map(|f| f.trim().parse::<f64>()).collect();
        let row = row.map_err(|e| format!("row {} of the CSV is not numeric: {e}", n + 1))?;
        if row.len() != names.len() {
            return Err(format!(
                "row {} has {} fields but the header has {}",
                n + 1,
                row.len(),
                names.len()
            ));
        }
        rows.push(row);
    }
    Ok((names, rows))
}
