"""Linear modes of a scenario at its equilibrium: :func:`modes`."""

from __future__ import annotations

import os
from typing import Mapping, Optional, Sequence, Union

from . import _native
from .result import Value


def modes(
    scenario: Union[str, "os.PathLike[str]"],
    set: Optional[Mapping[str, Value]] = None,
    states: Optional[Sequence[str]] = None,
) -> _native.ModalAnalysis:
    """The linear modes of a scenario's model about its equilibrium, as ``attitude
    modes SCENARIO`` reports them (``.to_dict()`` is its ``--json``).

    ``set`` overrides parameters, equilibrium states and held inputs by name;
    ``states`` names the states linearised, the others held (default: the
    scenario's ``mode_states``, else all). A point that is not an equilibrium of
    those states raises ``ValueError`` naming the largest derivative.
    """
    return _native.modes(
        os.fspath(scenario),
        dict(set) if set is not None else None,
        list(states) if states is not None else None,
    )
