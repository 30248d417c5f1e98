"""Shared fixtures of the pydq tests: the repository's root and the UR10e-on-a-rail model."""

from pathlib import Path

import numpy as np
import pytest

import pydq

ROOT = Path(__file__).resolve().parents[3]
MODEL = ROOT / "models" / "ur10e_rail.toml"

# Table 5.10's joint rates (rad/s; rail, J2, ..., J7): smm::free_response::TABLE_5_10.
TABLE_5_10 = np.array([0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="session")
def model() -> pydq.Model:
    return pydq.Model.load(MODEL)


@pytest.fixture(scope="session")
def x0(model: pydq.Model) -> np.ndarray:
    """The thesis's initial condition (Sec. 5.3.1): Table 5.5's configuration, Table 5.10's rates."""
    return model.initial_state(model.reference_gamma, TABLE_5_10)
