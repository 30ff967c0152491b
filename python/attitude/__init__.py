"""attitude: attitude-dynamics plants for spacecraft and aircraft, from Python.

The models of Tewari's chapter on attitude dynamics, over the project's Rust model
core (one engine for this package, the command line, the FMUs and the plant
server; the numbers are the same bit for bit). SI units and radians throughout;
the quaternion (q1, q2, q3, q4), q4 scalar, rotates the reference frame into the
body frame.

- The catalog: :func:`models`, :func:`controllers`, :func:`model`,
  :func:`scenarios` (the chapter's examples).
- Runs: :func:`run` a scenario (built-in name or TOML file) into a
  :class:`RunResult` of numpy columns (``.to_pandas()``, ``.to_polars()``).
- A plant to step: :class:`Plant` (``step``, ``state``/``outputs`` views, ``set``,
  ``save``/``restore``, pickling, ``reset``, ``linearize``, ``modes``), and
  :func:`modes` of a scenario at its equilibrium.
- Many runs on every core: :func:`simulate_batch` (the GIL released).
- The environment and closed forms over numpy arrays: :func:`atmosphere`,
  :func:`gravity`, :func:`spin_axis_maneuver`, :func:`rest_to_rest`,
  :func:`principal_axes`.
- The plant server: :class:`PlantClient`, :class:`RemotePlant`,
  :class:`TelemetryFeed`; on another host, over Zenoh: ``import attitude.remote``
  (``attitude.remote.RemotePlantClient``, the ``attitude[remote]`` extra).
- Gymnasium environments: ``import attitude.gym`` (the ``attitude[gym]`` extra).
- 3D views in Rerun: :func:`view` a run, :func:`view_runs` to overlay many (the
  ``attitude[view]`` extra; ``python -m attitude.view`` and ``python -m
  attitude.monitor`` on the command line).
- Monte Carlo campaigns, on every core or a Dask cluster: ``import attitude.campaign``
  (``attitude.campaign.run(spec, out=DIR, client=None)``).

Errors are ``ValueError`` (a value that cannot be used), ``KeyError`` (an unknown
name), :class:`IntegrationError` (a step that cannot be taken) and
:class:`PlantServerError`, each with the core's one sentence; a call that fails
leaves a plant as it was.
"""

import warnings

from ._native import (
    DefaultExperiment,
    IntegrationError,
    Linearization,
    ModalAnalysis,
    Mode,
    ModelInfo,
    Plant,
    PlantClient,
    PlantServerError,
    RemotePlant,
    ScenarioInfo,
    Snapshot,
    TelemetryFeed,
    TelemetrySample,
    Variable,
    __version__,
    controllers,
    model,
    models,
    output_times,
    scenarios,
)
from .batch import simulate_batch
from .closed_forms import (
    Atmosphere,
    Gravity,
    PrincipalAxes,
    RestToRest,
    SpinAxisManeuver,
    atmosphere,
    gravity,
    principal_axes,
    rest_to_rest,
    spin_axis_maneuver,
)
from .linear import modes
from .result import RunResult, run
from .view import view, view_runs

# `python -m attitude.view` runs the module this package has already imported (for the
# function attitude.view); runpy warns of that, and the warning says nothing to a user.
warnings.filterwarnings("ignore", message="'attitude.view' found in sys.modules", category=RuntimeWarning)

__all__ = [
    "Atmosphere",
    "DefaultExperiment",
    "Gravity",
    "IntegrationError",
    "Linearization",
    "ModalAnalysis",
    "Mode",
    "ModelInfo",
    "Plant",
    "PlantClient",
    "PlantServerError",
    "PrincipalAxes",
    "RemotePlant",
    "RestToRest",
    "RunResult",
    "ScenarioInfo",
    "Snapshot",
    "SpinAxisManeuver",
    "TelemetryFeed",
    "TelemetrySample",
    "Variable",
    "__version__",
    "atmosphere",
    "controllers",
    "gravity",
    "model",
    "models",
    "modes",
    "output_times",
    "principal_axes",
    "rest_to_rest",
    "run",
    "scenarios",
    "simulate_batch",
    "spin_axis_maneuver",
    "view",
    "view_runs",
]
