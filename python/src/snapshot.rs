//! A plant's saved state, one Python type for a plant in process and one on the plant
//! server: the server's snapshot words (`attitude_ipc::snapshot`), so a state saved
//! from either restores into the other and continues bit for bit.

use attitude::ModelDescription;
use attitude::simulator::PlantSnapshot;
use attitude_ipc::snapshot::{decode, encode, snapshot_len};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// Everything that determines a plant's future: from `Plant.save()` or
/// `RemotePlant.save()`, for `restore()` on a plant of the same model (in process
/// or on a plant server). Picklable; compared bit for bit.
#[pyclass(module = "attitude", frozen)]
pub struct Snapshot {
    /// The model it was saved from.
    #[pyo3(get)]
    pub model: String,
    /// The plant time when saved [s].
    #[pyo3(get)]
    pub time: f64,
    /// The words: exact integers and the plant's numbers, with a checksum.
    pub words: Vec<f64>,
}

#[pymethods]
impl Snapshot {
    /// A snapshot from its parts (what pickling stores).
    #[new]
    fn new(model: String, time: f64, words: Vec<f64>) -> Self {
        Snapshot { model, time, words }
    }

    /// The words as a float64 array (a copy).
    #[getter]
    fn words<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.words)
    }

    /// Raises ValueError unless the words are a snapshot of the catalog model the
    /// snapshot names, at the time it says (what every restore checks first).
    fn check(&self) -> PyResult<()> {
        self.checked()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let s = slf.get();
        let args = (s.model.clone(), s.time, s.words.clone());
        PyTuple::new(
            slf.py(),
            [slf.get_type().into_any(), args.into_pyobject(slf.py())?.into_any()],
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<Snapshot>().is_ok_and(|o| {
            let o = o.get();
            o.model == self.model
                && o.time.to_bits() == self.time.to_bits()
                && o.words.len() == self.words.len()
                && o.words.iter().zip(&self.words).all(|(a, b)| a.to_bits() == b.to_bits())
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Snapshot(model={:?}, time={:?}, {} words)",
            self.model,
            self.time,
            self.words.len()
        )
    }
}

impl Snapshot {
    /// The snapshot of a plant of `d` in process.
    pub fn of(d: &'static ModelDescription, s: &PlantSnapshot) -> Self {
        let mut words = vec![0.0; snapshot_len(d)];
        let n = encode(d, s, &mut words);
        words.truncate(n);
        Snapshot {
            model: s.model.clone(),
            time: s.time,
            words,
        }
    }

    /// The plant snapshot these words hold, for a plant of `d`; a `ValueError` with
    /// the reason when they are of another model or damaged.
    pub fn decoded(&self, d: &'static ModelDescription) -> PyResult<PlantSnapshot> {
        let s = decode(d, &self.words).map_err(PyValueError::new_err)?;
        self.agrees_with(&s)?;
        Ok(s)
    }

    /// Checks that `model` and `time` are what the words hold, decoding them by the
    /// model the snapshot names (for a plant on a server, which decodes the words
    /// itself and would otherwise never see the two fields).
    pub fn checked(&self) -> PyResult<()> {
        let entry = attitude::models::find(&self.model)
            .or_else(|| attitude::controllers::find(&self.model))
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "the snapshot names the model {:?}, which the catalog has not",
                    self.model
                ))
            })?;
        self.decoded(entry.description).map(|_| ())
    }

    /// Refuses a snapshot whose `model` or `time` field is not what its words hold:
    /// one made or edited by hand would otherwise restore a state it does not describe.
    fn agrees_with(&self, s: &PlantSnapshot) -> PyResult<()> {
        if s.model != self.model || s.time.to_bits() != self.time.to_bits() {
            return Err(PyValueError::new_err(format!(
                "the snapshot says model {:?} at t = {:?} s, but its words hold {:?} at t = {:?} s",
                self.model, self.time, s.model, s.time
            )));
        }
        Ok(())
    }
}
