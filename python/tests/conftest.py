"""Fixtures: the FMUs the command line packages and a plant server per test."""

from __future__ import annotations

from pathlib import Path
from typing import Iterator

import pytest

from support import Server, cli, unique_service


@pytest.fixture(scope="session")
def fmus(tmp_path_factory) -> Path:
    """Every catalog model's FMI 2.0 FMU, packaged by ``attitude fmu``."""
    out = tmp_path_factory.mktemp("fmus")
    cli("fmu", "--out", str(out), "--fmi", "2")
    return out


@pytest.fixture
def server() -> Iterator[Server]:
    """A plant server for one test."""
    s = Server(unique_service("server"))
    try:
        yield s
    finally:
        s.stop()
