//! One run's result as a record, and its bytes: what the journal keeps and what a
//! Dask worker sends back.
//!
//! Layout (little-endian): run index u64; the dispersed values (u32 count, f64
//! each); the metrics (likewise); the failure sentence (u32 byte count, UTF-8; count
//! u32::MAX for none); the envelope samples (u32 count, f64 each). Every f64 travels
//! as its bits, so a record read back is the record written, bit for bit.

/// One run's result.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// The run's index.
    pub run: u64,
    /// The dispersed values, as [`crate::plan::Plan::columns`] names them.
    pub values: Vec<f64>,
    /// The metrics, in the campaign's order (NaN for a run that failed).
    pub metrics: Vec<f64>,
    /// Why the run failed to integrate or to start, if it did.
    pub failure: Option<String>,
    /// The envelopes' samples, point by point, each point the envelope variables
    /// in order (empty for runs past `envelope_runs`).
    pub envelope: Vec<f64>,
}

/// Why bytes are not a record.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("a run record is malformed: {0}")]
pub struct RecordError(pub &'static str);

fn put_f64s(out: &mut Vec<u8>, values: &[f64]) {
    out.extend_from_slice(&(values.len() as u32).to_le_bytes());
    for v in values {
        out.extend_from_slice(&v.to_bits().to_le_bytes());
    }
}

/// Reads little-endian fields off the front of a byte slice.
struct Reader<'a>(&'a [u8]);

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], RecordError> {
        if self.0.len() < n {
            return Err(RecordError("it ends early"));
        }
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        Ok(head)
    }

    fn u32(&mut self) -> Result<u32, RecordError> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes")))
    }

    fn u64(&mut self) -> Result<u64, RecordError> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8 bytes")))
    }

    fn f64s(&mut self) -> Result<Vec<f64>, RecordError> {
        let n = self.u32()? as usize;
        if n > self.0.len() / 8 {
            return Err(RecordError("a count exceeds its bytes"));
        }
        (0..n).map(|_| self.u64().map(f64::from_bits)).collect()
    }
}

impl RunRecord {
    /// The record's bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(16 + 8 * (self.values.len() + self.metrics.len() + self.envelope.len()));
        out.extend_from_slice(&self.run.to_le_bytes());
        put_f64s(&mut out, &self.values);
        put_f64s(&mut out, &self.metrics);
        match &self.failure {
            Some(text) => {
                out.extend_from_slice(&(text.len() as u32).to_le_bytes());
                out.extend_from_slice(text.as_bytes());
            }
            None => out.extend_from_slice(&u32::MAX.to_le_bytes()),
        }
        put_f64s(&mut out, &self.envelope);
        out
    }

    /// The record these bytes hold, all of them.
    pub fn from_bytes(bytes: &[u8]) -> Result<RunRecord, RecordError> {
        let mut r = Reader(bytes);
        let run = r.u64()?;
        let values = r.f64s()?;
        let metrics = r.f64s()?;
        let failure = match r.u32()? {
            u32::MAX => None,
            n => Some(
                String::from_utf8(r.take(n as usize)?.to_vec())
                    .map_err(|_| RecordError("its sentence is not UTF-8"))?,
            ),
        };
        let envelope = r.f64s()?;
        if !r.0.is_empty() {
            return Err(RecordError("bytes follow its end"));
        }
        Ok(RunRecord {
            run,
            values,
            metrics,
            failure,
            envelope,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_reads_back_bit_for_bit() {
        let r = RunRecord {
            run: 1 << 35,
            values: vec![1.5, -0.0, f64::from_bits(0x7ff8_0000_dead_beef)],
            metrics: vec![f64::INFINITY, 3.0],
            failure: Some("the step failed at t = 3 s: überlauf".into()),
            envelope: vec![],
        };
        let back = RunRecord::from_bytes(&r.to_bytes()).unwrap();
        assert_eq!(back.to_bytes(), r.to_bytes());
        assert_eq!(back.values[2].to_bits(), 0x7ff8_0000_dead_beef);
        let bytes = r.to_bytes();
        for cut in 0..bytes.len() {
            assert!(RunRecord::from_bytes(&bytes[..cut]).is_err(), "cut at {cut}");
        }
    }
}
