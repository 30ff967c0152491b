//! The step record a controller writes with `--record`, and its reader.
//!
//! A test replays the record in process and compares the outputs bit for bit, so
//! every number is written with `{:?}`, which round-trips an f64 exactly. Format:
//!
//! ```text
//! # attitude step record v1
//! # model,RigidSpacecraft
//! # override,omega_x,0.0          (one line per override sent at creation)
//! # step_s,0.01
//! time_s,M_x,M_y,M_z,omega_x,...  (inputs, then all outputs by name)
//! 0.01,-1.0,2.0,...               (one row per step: time after it, inputs held
//!                                  over it, outputs at its end)
//! ```

use std::io::{self, BufRead, Write};

/// Writes a record; the header is written by [`RecordWriter::new`].
pub struct RecordWriter<W: Write> {
    out: W,
}

impl<W: Write> RecordWriter<W> {
    /// Writes the header: model, overrides, step, then the column names.
    pub fn new(
        mut out: W,
        model: &str,
        overrides: &[(&str, f64)],
        step_s: f64,
        input_names: &[&str],
        output_names: &[&str],
    ) -> io::Result<Self> {
        writeln!(out, "# attitude step record v1")?;
        writeln!(out, "# model,{model}")?;
        for (name, value) in overrides {
            writeln!(out, "# override,{name},{value:?}")?;
        }
        writeln!(out, "# step_s,{step_s:?}")?;
        write!(out, "time_s")?;
        for n in input_names.iter().chain(output_names) {
            write!(out, ",{n}")?;
        }
        writeln!(out)?;
        Ok(RecordWriter { out })
    }

    /// One step: time after it \[s\], inputs held over it, outputs at its end.
    /// Allocates nothing (the writer buffers).
    pub fn row(&mut self, time_s: f64, inputs: &[f64], outputs: &[f64]) -> io::Result<()> {
        write!(self.out, "{time_s:?}")?;
        for v in inputs.iter().chain(outputs) {
            write!(self.out, ",{v:?}")?;
        }
        writeln!(self.out)
    }

    /// Flushes and returns the writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// A record read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Model name.
    pub model: String,
    /// Overrides sent at creation, in order.
    pub overrides: Vec<(String, f64)>,
    /// Step length \[s\].
    pub step_s: f64,
    /// Column names after `time_s`.
    pub columns: Vec<String>,
    /// Rows: time, then the values of `columns`.
    pub rows: Vec<Vec<f64>>,
}

/// Why a record could not be read.
#[derive(Debug)]
pub enum RecordError {
    /// Reading failed.
    Io(io::Error),
    /// A line is not what the format says.
    Format {
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        what: &'static str,
    },
}

impl std::fmt::Display for RecordError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RecordError::Io(e) => write!(f, "the record could not be read: {e}"),
            RecordError::Format { line, what } => write!(f, "line {line} of the record is malformed: {what}"),
        }
    }
}

impl std::error::Error for RecordError {}

/// Reads a record written by [`RecordWriter`].
pub fn read_record(input: impl BufRead) -> Result<Record, RecordError> {
    let mut rec = Record {
        model: String::new(),
        overrides: Vec::new(),
        step_s: f64::NAN,
        columns: Vec::new(),
        rows: Vec::new(),
    };
    for (i, line) in input.lines().enumerate() {
        let line = line.map_err(RecordError::Io)?;
        let bad = |what| RecordError::Format { line: i + 1, what };
        let number = |s: &str| s.parse::<f64>().map_err(|_| bad("a value is not a number"));
        if let Some(meta) = line.strip_prefix("# ") {
            let fields: Vec<&str> = meta.split(',').collect();
            match fields.as_slice() {
                ["model", m] => rec.model = m.to_string(),
                ["override", n, v] => rec.overrides.push((n.to_string(), number(v)?)),
                ["step_s", v] => rec.step_s = number(v)?,
                _ => {}
            }
        } else if rec.columns.is_empty() {
            let mut names = line.split(',');
            if names.next() != Some("time_s") {
                return Err(bad("the column header must start with time_s"));
            }
            rec.columns = names.map(str::to_string).collect();
        } else {
            let row = line.split(',').map(number).collect::<Result<Vec<f64>, _>>()?;
            if row.len() != rec.columns.len() + 1 {
                return Err(bad("a row has the wrong number of values"));
            }
            rec.rows.push(row);
        }
    }
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_exactly() {
        let mut w = RecordWriter::new(Vec::new(), "M", &[("a", 0.1 + 0.2)], 0.01, &["u"], &["y1", "y2"]).unwrap();
        w.row(0.01, &[1.0 / 3.0], &[f64::MIN_POSITIVE, -2.5e300]).unwrap();
        let bytes = w.finish().unwrap();
        let r = read_record(&bytes[..]).unwrap();
        assert_eq!(r.model, "M");
        assert_eq!(r.overrides, vec![("a".to_string(), 0.1 + 0.2)]);
        assert_eq!(r.columns, vec!["u", "y1", "y2"]);
        assert_eq!(r.rows, vec![vec![0.01, 1.0 / 3.0, f64::MIN_POSITIVE, -2.5e300]]);
    }
}
