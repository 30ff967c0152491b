"""Runs of scenarios: :func:`run` and its :class:`RunResult`."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Dict, Iterator, List, Mapping, Optional, Union

import numpy as np

from . import _native

if TYPE_CHECKING:  # the data-frame libraries are optional extras
    import pandas
    import polars

#: A value a variable can be set to: a number, or a Boolean for a Boolean variable.
Value = Union[float, int, bool]


class RunResult:
    """The rows of a run: ``time``, then the inputs, the states and the calculated
    outputs (the CLI's CSV columns), each a float64 numpy array.

    ``result["omega_x"]`` is a column (a view of :attr:`data`), ``result.time`` the
    output times; ``to_pandas()`` and ``to_polars()`` give data frames with the same
    columns. The numbers are those of ``attitude run ... --csv`` bit for bit.

    Attributes: ``scenario`` (its name), ``model`` (the model it ran), ``columns``
    (``time``, the inputs, the states, the calculated outputs), ``units`` (each
    column's unit by name, FMI notation), ``data`` (rows by columns, float64,
    ``[T, len(columns)]``) and ``parameters`` (the parameter values the run used, by
    name).
    """

    __slots__ = ("scenario", "model", "columns", "units", "data", "parameters", "_index")

    def __init__(self, native: Any) -> None:
        #: The scenario's name.
        self.scenario: str = native.scenario
        #: The model it ran.
        self.model: str = native.model
        #: Column names: ``time``, the inputs, the states, the calculated outputs.
        self.columns: List[str] = list(native.columns)
        #: Each column's unit (FMI notation).
        self.units: Dict[str, str] = dict(zip(native.columns, native.units))
        #: Rows by columns, float64, shape ``[T, len(columns)]``.
        self.data: np.ndarray = native.data
        #: The parameter values the run used, by name.
        self.parameters: Dict[str, float] = dict(native.parameters)
        self._index = {name: i for i, name in enumerate(self.columns)}

    @property
    def time(self) -> np.ndarray:
        """The output times [s]."""
        return self.data[:, 0]

    def __getitem__(self, name: str) -> np.ndarray:
        """The column called ``name`` (``KeyError`` naming the columns otherwise)."""
        try:
            return self.data[:, self._index[name]]
        except KeyError:
            raise KeyError(
                f"the run of {self.model} has no column named {name}; the columns are {', '.join(self.columns)}"
            ) from None

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __iter__(self) -> Iterator[str]:
        return iter(self.columns)

    def __len__(self) -> int:
        """The number of rows."""
        return int(self.data.shape[0])

    def to_dict(self) -> Dict[str, np.ndarray]:
        """Every column by name (views of :attr:`data`)."""
        return {name: self.data[:, i] for i, name in enumerate(self.columns)}

    def to_pandas(self) -> "pandas.DataFrame":
        """The rows as a pandas DataFrame (the ``attitude[pandas]`` extra)."""
        import pandas

        return pandas.DataFrame(self.data.copy(), columns=self.columns)

    def to_polars(self) -> "polars.DataFrame":
        """The rows as a polars DataFrame (the ``attitude[polars]`` extra)."""
        import polars

        return polars.DataFrame({name: self.data[:, i].copy() for i, name in enumerate(self.columns)})

    def __repr__(self) -> str:
        return f"RunResult({self.scenario!r}, model={self.model!r}, {len(self)} rows x {len(self.columns)} columns)"


def run(
    scenario: Union[str, "os.PathLike[str]"],
    set: Optional[Mapping[str, Value]] = None,
    stop_time: Optional[float] = None,
    output_interval: Optional[float] = None,
    tolerance: Optional[float] = None,
) -> RunResult:
    """Runs a scenario as ``attitude run`` does and returns its rows.

    ``scenario`` is a built-in name (``"ex13_2"``, see :func:`attitude.scenarios`) or
    the path of a scenario TOML file. ``set`` overrides parameters, equilibrium
    states and (for the whole run) inputs by name, as ``--set NAME=VALUE`` does;
    ``stop_time`` [s], ``output_interval`` [s] and ``tolerance`` (DP5(4)'s relative
    tolerance) override the scenario's. The GIL is released while it runs.

    Raises ``ValueError`` for a scenario or value that cannot be used, ``KeyError``
    for an unknown name, ``FileNotFoundError`` for a missing file and
    :class:`attitude.IntegrationError` for a run that fails on the way.
    """
    native = _native.run(
        os.fspath(scenario),
        dict(set) if set is not None else None,
        stop_time,
        output_interval,
        tolerance,
    )
    return RunResult(native)
