"""The natural cubic spline of the plots (drawn beam deflection lines) vs SciPy's."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from rotordrop_cli.plots._common import natural_spline


@pytest.mark.parametrize("n", [3, 4, 7, 40])
def test_natural_spline_matches_scipy_cubic_spline(n: int) -> None:
    rng = np.random.default_rng(n)
    x = np.cumsum(rng.uniform(0.01, 0.2, n))
    y = rng.normal(0.0, 1e-5, n)
    xf = np.linspace(x[0], x[-1], 30 * n)
    ref = CubicSpline(x, y, bc_type="natural")(xf)
    got = natural_spline(x, y, xf)
    assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(ref))


def test_natural_spline_interpolates_and_is_exact_for_a_straight_line() -> None:
    x = np.array([0.0, 0.1, 0.35, 0.4, 0.8])
    assert np.allclose(natural_spline(x, 2.0 * x - 1.0, np.linspace(0, 0.8, 17)),
                       2.0 * np.linspace(0, 0.8, 17) - 1.0, rtol=0, atol=1e-15)  # fmt: skip
    y = np.sin(7 * x)
    assert np.allclose(natural_spline(x, y, x), y, rtol=0, atol=1e-15)
