"""Many runs of one model at once: :func:`simulate_batch`."""

from __future__ import annotations

import os
from typing import List, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np

from . import _native


@overload
def simulate_batch(
    model: Union[str, "os.PathLike[str]"],
    values: "np.typing.ArrayLike",
    names: Sequence[str],
    stop_time: Optional[float] = ...,
    dt: Optional[float] = ...,
    *,
    outputs: Optional[Sequence[str]] = ...,
    tolerance: Optional[float] = ...,
    threads: Optional[int] = ...,
    on_error: Literal["raise"] = ...,
) -> np.ndarray: ...


@overload
def simulate_batch(
    model: Union[str, "os.PathLike[str]"],
    values: "np.typing.ArrayLike",
    names: Sequence[str],
    stop_time: Optional[float] = ...,
    dt: Optional[float] = ...,
    *,
    outputs: Optional[Sequence[str]] = ...,
    tolerance: Optional[float] = ...,
    threads: Optional[int] = ...,
    on_error: Literal["record"],
) -> Tuple[np.ndarray, List[Optional[str]]]: ...


def simulate_batch(
    model,
    values,
    names,
    stop_time=None,
    dt=None,
    *,
    outputs=None,
    tolerance=None,
    threads=None,
    on_error="raise",
):
    """Runs ``N = len(values)`` runs of one model on every core and returns their
    rows as one ``[N, T, n_out]`` float64 array.

    ``model`` is a catalog model (its defaults and default experiment) or a
    scenario (a built-in name or a TOML file, with its initial state, input
    schedule and experiment). Run ``i`` sets ``names[j]`` to ``values[i, j]`` over
    it, as ``attitude.run(model, set=...)`` does: a parameter, an initial
    (equilibrium) state, or an input held for the whole run. ``stop_time`` [s],
    ``dt`` (the output interval [s]) and ``tolerance`` override the experiment's.
    The ``T`` rows are at :func:`attitude.output_times` (``k dt``, then the stop
    time); the ``n_out`` columns are the states then the calculated outputs, or
    the inputs, states and outputs named in ``outputs``.

    The GIL is released; ``threads`` threads (default: every core) take runs in
    index order and each run is the scenario runner's alone, so the numbers equal
    ``attitude.run``'s bit for bit whatever the thread count. With ``on_error =
    "raise"`` a failed run raises (the lowest failing index, its sentence after
    ``run i:``); with ``"record"`` the result is ``(array, errors)``, a failed run's
    rows NaN from its failure on and ``errors[i]`` its sentence (None for a run
    that succeeded).
    """
    array = np.ascontiguousarray(values, dtype=np.float64)
    names = list(names)
    if array.ndim == 1 and len(names) == 1:
        array = array.reshape(-1, 1)
    if array.ndim != 2:
        raise ValueError(f"values must be a [N, {len(names)}] array (one row per run), not of shape {array.shape}")
    result, errors = _native.simulate_batch(
        os.fspath(model),
        array,
        names,
        stop_time,
        dt,
        outputs=list(outputs) if outputs is not None else None,
        tolerance=tolerance,
        threads=threads,
        on_error=on_error,
    )
    if on_error == "record":
        return result, errors
    return result
