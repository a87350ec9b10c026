"""The exact enumeration solver against closed-form answers and DAQP."""

import numpy as np
import pytest

from nmpc_teach import qp
from nmpc_teach.controllers.fastqp import solve_daqp
from nmpc_teach.enumeration import solve_qp_enumeration


def test_a_box_projection_is_the_clipped_point_with_its_active_rows():
    """min ½‖z − a‖² s.t. z ≤ 1, −z ≤ 1 (rows 2i, 2i+1 per entry): z = clip(a, −1, 1)."""
    a = np.array([2.0, -0.3, -4.0])
    A = np.vstack([np.eye(3), -np.eye(3)])
    z, active = solve_qp_enumeration(np.eye(3), -a, A, np.ones(6))
    np.testing.assert_allclose(z, [1.0, -0.3, -1.0], atol=1e-12)
    assert sorted(active) == [0, 5]


def test_conflicting_rows_are_infeasible():
    z, active = solve_qp_enumeration(np.eye(1), np.zeros(1), np.array([[1.0], [-1.0]]), np.array([-1.0, -1.0]))
    assert z is None and active == ()


@pytest.mark.parametrize("seed", range(8))
def test_random_strictly_convex_qps_agree_with_daqp(seed):
    rng = np.random.default_rng(seed)
    n, r = 3, 6
    L = rng.normal(size=(n, n))
    P = L @ L.T + 0.5 * np.eye(n)
    q, A = rng.normal(size=n), rng.normal(size=(r, n))
    b = rng.uniform(-0.5, 1.0, size=r)
    z, active = solve_qp_enumeration(P, q, A, b)
    z_daqp, status = solve_daqp(P, q, A, b)
    if z is None:
        assert z_daqp is None and status == "infeasible"
    else:
        np.testing.assert_allclose(z, z_daqp, atol=1e-7)
        assert np.all(A @ z <= b + 1e-9)


def test_qp_keeps_the_name_notebook_02_calls():
    assert qp.solve_qp_enumeration is solve_qp_enumeration
