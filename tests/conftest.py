"""Shared fixtures: the paper's hand in core units."""

from __future__ import annotations

import numpy as np
import pytest

PHI1, PHI2 = np.radians(25.0), np.radians(45.0)


@pytest.fixture
def paper_grid() -> dict[str, np.ndarray]:
    """A coarse version of the paper's grid (r, x_c, tau_r/k_r) as broadcast arrays."""
    r = np.array([0.1, 0.3, 0.5, 0.7, 0.9])
    x_c = np.round(np.arange(0.0, 1.0001, 0.01), 10)
    rho = np.round(np.arange(0.1, 3.0001, 0.1), 10)
    R, X, P = np.meshgrid(r, x_c, rho, indexing="ij")
    return {"r": R, "x_c": X, "torque_ratio": P}
