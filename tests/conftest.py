"""Shared fixtures: the bundled three-cylinder engine, loaded and as a dict to mutate in error
tests (modules about another engine define their own ``engine``)."""

from __future__ import annotations

import copy
import tomllib

import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def three_cylinder_dict() -> dict:
    from cranktrain.spec import example_path

    return tomllib.loads(example_path("three-cylinder").read_text())


@pytest.fixture
def engine_dict(three_cylinder_dict) -> dict:
    """A fresh, mutable copy of the three-cylinder engine file."""
    return copy.deepcopy(three_cylinder_dict)


@pytest.fixture(scope="module")
def engine():
    """The bundled three-cylinder engine (one per test module)."""
    from cranktrain.spec import load_engine

    return load_engine("three-cylinder")
