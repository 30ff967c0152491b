"""Type stubs of the native module ``attitude._native`` (the Rust extension).

Everything here is re-exported by ``attitude``; see its docstrings there.
"""

from typing import Any, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

FloatArray = npt.NDArray[np.float64]
#: Inputs to a step: one float per model input (a float64 array is read in place).
Inputs = Union[FloatArray, Sequence[float]]
#: A value a variable can be set to.
Value = Union[float, int, bool]

class IntegrationError(RuntimeError):
    """A step could not be taken: the integrator failed, an output would not be
    finite, or the model panicked. The plant is as it was before the call."""

class PlantServerError(RuntimeError):
    """The plant server refused a request, or no usable response came."""

    #: The server's status name (``"UnknownPlant"``, ``"InvalidArgument"`` ...), or
    #: None when the transport failed.
    status: Optional[str]

class Variable:
    """One variable of a model."""

    name: str
    #: ``"parameter"``, ``"input"``, ``"state"`` or ``"output"``.
    group: str
    #: Index within its group.
    index: int
    #: ``"Real"``, ``"Integer"`` or ``"Boolean"``.
    type: str
    unit: str
    default: float
    min: float
    max: float
    nominal: float
    unwrapped: bool
    description: str
    @property
    def range(self) -> Tuple[float, float]: ...

class DefaultExperiment:
    start_time: float
    stop_time: float
    step_size: float
    tolerance: float

class ModelInfo:
    """A model of the catalog (or a controller) and its variables by group."""

    @property
    def name(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def documentation(self) -> str: ...
    @property
    def parameters(self) -> Tuple[Variable, ...]: ...
    @property
    def inputs(self) -> Tuple[Variable, ...]: ...
    @property
    def states(self) -> Tuple[Variable, ...]: ...
    @property
    def outputs(self) -> Tuple[Variable, ...]: ...
    @property
    def variables(self) -> Tuple[Variable, ...]: ...
    @property
    def default_experiment(self) -> DefaultExperiment: ...
    @property
    def view(self) -> Dict[str, Any]: ...
    def __getitem__(self, name: str) -> Variable: ...
    def __contains__(self, name: str) -> bool: ...

class ScenarioInfo:
    """A built-in scenario."""

    name: str
    model: str
    title: str
    description: str
    stop_time: float
    output_interval: float

def models() -> List[ModelInfo]:
    """Every model of the catalog, in its fixed order."""

def controllers() -> List[ModelInfo]:
    """Every controller of the catalog."""

def model(name: str) -> ModelInfo:
    """The model or controller called ``name`` (``KeyError`` naming the models otherwise)."""

def scenarios() -> List[ScenarioInfo]:
    """Every built-in scenario."""

class RunData:
    scenario: str
    model: str
    columns: List[str]
    units: List[str]
    data: npt.NDArray[np.float64]
    parameters: Dict[str, float]

def run(
    scenario: str,
    set: Optional[Dict[str, Value]] = None,
    stop_time: Optional[float] = None,
    output_interval: Optional[float] = None,
    tolerance: Optional[float] = None,
) -> RunData: ...

class Snapshot:
    """Everything that determines a plant's future (``Plant.save``, ``RemotePlant.save``)."""

    def __init__(self, model: str, time: float, words: Sequence[float]) -> None: ...
    @property
    def model(self) -> str: ...
    @property
    def time(self) -> float: ...
    @property
    def words(self) -> FloatArray: ...
    def check(self) -> None:
        """Raises ValueError unless the words are a snapshot of the catalog model the
        snapshot names, at the time it says (what every restore checks first)."""

class Linearization:
    """dx/dt = A x + B u, y = C x + D u; unpacks as ``A, B, C, D``."""

    A: FloatArray
    B: FloatArray
    C: FloatArray
    D: FloatArray
    state_names: List[str]
    input_names: List[str]
    output_names: List[str]
    def __iter__(self) -> Iterator[FloatArray]: ...
    def __len__(self) -> int: ...

class Mode:
    """One linear mode (a real eigenvalue or a complex pair)."""

    name: Optional[str]
    re: float
    im: float
    omega_n: float
    zeta: Optional[float]
    period: Optional[float]
    time_constant: Optional[float]
    settling_time: Optional[float]
    @property
    def eigenvalue(self) -> complex: ...
    def to_dict(self) -> Dict[str, Optional[Union[str, float]]]: ...

class ModalAnalysis:
    """Every eigenvalue and the modes, fastest-decaying last; iterates over the modes."""

    states: List[str]
    eigenvalues: npt.NDArray[np.complex128]
    modes: List[Mode]
    def __iter__(self) -> Iterator[Mode]: ...
    def __len__(self) -> int: ...
    def __getitem__(self, index: int) -> Mode: ...
    def to_dict(self) -> Dict[str, object]: ...

def modes(
    scenario: str, set: Optional[Dict[str, Value]] = None, states: Optional[List[str]] = None
) -> ModalAnalysis: ...

class Plant:
    """A plant of a catalog model (or a controller), stepped from Python."""

    def __init__(self, model: str, *, tolerance: Optional[float] = None, **values: Value) -> None: ...
    def step(self, inputs: Optional[Inputs], h: float) -> None:
        """Holds ``inputs`` over exactly ``h`` seconds and advances."""
    def advance_to(self, inputs: Optional[Inputs], t_end: float) -> None:
        """As ``step``, to the absolute time ``t_end`` [s]."""
    def steps(self, inputs: Optional[Inputs], h: float, n: int) -> FloatArray:
        """``n`` steps in Rust (GIL released); the all-outputs after each, ``[n, n_all]``. A failure at the first step leaves the plant, inputs included, as it was."""
    def set(self, **values: Value) -> None:
        """Sets parameters, states and inputs by name, all or none."""
    def __getitem__(self, name: str) -> float: ...
    def __setitem__(self, name: str, value: Value) -> None: ...
    @property
    def model(self) -> str: ...
    @property
    def description(self) -> ModelInfo: ...
    @property
    def time(self) -> float: ...
    @property
    def state(self) -> FloatArray: ...
    @property
    def outputs(self) -> FloatArray: ...
    @property
    def all_outputs(self) -> FloatArray: ...
    @property
    def inputs(self) -> FloatArray: ...
    @property
    def parameters(self) -> FloatArray: ...
    @property
    def parameter_names(self) -> Tuple[str, ...]: ...
    @property
    def input_names(self) -> Tuple[str, ...]: ...
    @property
    def state_names(self) -> Tuple[str, ...]: ...
    @property
    def output_names(self) -> Tuple[str, ...]: ...
    def derivatives(self) -> FloatArray: ...
    def stats(self) -> Dict[str, int]: ...
    def save(self) -> Snapshot: ...
    def restore(self, snapshot: Snapshot) -> None: ...
    def reset(self) -> None: ...
    def linearize(self) -> Linearization: ...
    def modes(self, states: Optional[List[str]] = None) -> ModalAnalysis: ...

def simulate_batch(
    model: str,
    values: FloatArray,
    names: List[str],
    stop_time: Optional[float] = None,
    dt: Optional[float] = None,
    *,
    outputs: Optional[List[str]] = None,
    tolerance: Optional[float] = None,
    threads: Optional[int] = None,
    on_error: str = "raise",
) -> Tuple[npt.NDArray[np.float64], List[Optional[str]]]: ...
# Campaigns: used by attitude.campaign (not re-exported by attitude).
def campaign_run_local(
    spec: str, is_path: bool, base_dir: str, out: str, threads: int = 0, resume: bool = False
) -> Tuple[str, bool]: ...
def campaign_run_chunk(spec_text: str, base_dir: str, runs: List[int]) -> bytes: ...
def campaign_records(dir: str) -> List[Tuple[int, bool, str]]: ...
def campaign_rerun(dir: str, runs: List[int]) -> List[Tuple[RunData, Optional[str]]]: ...

class CampaignDriver:
    def __init__(self, spec: str, is_path: bool, base_dir: str, out: str, resume: bool = False) -> None: ...
    @property
    def spec_text(self) -> str: ...
    @property
    def base_dir(self) -> str: ...
    @property
    def runs(self) -> int: ...
    @property
    def pending(self) -> List[int]: ...
    def append(self, frames: bytes) -> Tuple[List[int], int]: ...
    def finish(self) -> Tuple[str, bool]: ...

def output_times(stop_time: float, dt: float) -> FloatArray:
    """The times [s] of a run's rows: ``k dt`` below the stop time, then the stop time."""

def atmosphere_arrays(altitude: FloatArray) -> List[FloatArray]: ...
def gravity_arrays(radius: FloatArray, latitude: FloatArray, constants: str) -> List[FloatArray]: ...
def spin_axis_arrays(
    j_xx: FloatArray, j_zz: FloatArray, spin_rate: FloatArray, deflection: FloatArray, pulse_width: FloatArray
) -> List[FloatArray]: ...
def rest_to_rest_arrays(
    inertia: FloatArray,
    angle: FloatArray,
    torque: Optional[FloatArray] = None,
    time: Optional[FloatArray] = None,
    pulse_width: Optional[FloatArray] = None,
) -> List[FloatArray]: ...
def principal_axes_arrays(tensors: npt.NDArray[np.float64]) -> Tuple[FloatArray, FloatArray]: ...

class PlantClient:
    """A connection to a plant server on this host."""

    def __init__(
        self,
        service: str = "attitude/plant",
        *,
        prefix: Optional[str] = None,
        deadline: float = 1.0,
        connect_timeout: float = 10.0,
        wait: str = "busy-poll",
    ) -> None: ...
    def create(
        self,
        model: str,
        *,
        initial_state: Optional[Sequence[float]] = None,
        tolerance: Optional[float] = None,
        **values: Value,
    ) -> "RemotePlant": ...
    def attach(self, handle: int, model: str) -> "RemotePlant":
        """Drives a plant another client created (a campaign's external controller is
        handed ``ATTITUDE_PLANT`` and ``ATTITUDE_MODEL``)."""
    def batch(self, plants: Sequence["RemotePlant"], inputs: Optional[Sequence[Sequence[float]]], h: float) -> None: ...
    def describe(self, model: str, index: int) -> Dict[str, object]: ...
    @property
    def last_work_steps(self) -> int: ...
    @property
    def service(self) -> str: ...

class RemotePlant:
    """A plant on a plant server."""

    def step(self, inputs: Optional[Sequence[float]], h: float) -> None: ...
    def set_inputs(self, inputs: Sequence[float]) -> None: ...
    def refresh(self) -> None: ...
    def save(self) -> Snapshot: ...
    def restore(self, snapshot: Snapshot) -> None: ...
    def reset(self) -> None: ...
    def destroy(self) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def work_budget_steps(self) -> int: ...
    @property
    def model(self) -> str: ...
    @property
    def state(self) -> FloatArray: ...
    @property
    def outputs(self) -> FloatArray: ...
    @property
    def all_outputs(self) -> FloatArray: ...
    @property
    def start_values(self) -> Dict[str, float]: ...
    @property
    def parameter_names(self) -> Tuple[str, ...]: ...
    @property
    def input_names(self) -> Tuple[str, ...]: ...
    @property
    def state_names(self) -> Tuple[str, ...]: ...
    @property
    def output_names(self) -> Tuple[str, ...]: ...

class TelemetrySample:
    plant: int
    sample: int
    time: float
    model: str
    outputs: FloatArray

class TelemetryFeed:
    """A subscription to a plant server's telemetry."""

    def __init__(
        self, service: str = "attitude/plant", *, prefix: Optional[str] = None, connect_timeout: float = 10.0
    ) -> None: ...
    def receive(self) -> Optional[TelemetrySample]: ...
