"""The stacked 3x3 helpers against LAPACK (numpy.linalg), bit for bit where they skip it, and
the single run's packing of the inverse mass matrix."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polhode.core import symmetric3

positive = st.floats(min_value=symmetric3.EXACT_RANGE[0], max_value=symmetric3.EXACT_RANGE[1],
                     allow_nan=False, allow_infinity=False)


def _diagonal_stack(d):
    m = np.zeros((len(d), 3, 3))
    m[:, (0, 1, 2), (0, 1, 2)] = d
    return m


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(positive, positive, positive), min_size=1, max_size=40))
def test_diagonal_stacks_give_lapacks_numbers_bit_for_bit(rows):
    m = _diagonal_stack(np.array(rows))
    assert np.array_equal(symmetric3.eigvalsh(m), np.linalg.eigvalsh(m))
    inv = symmetric3.inv(m)
    ref = np.linalg.inv(m)
    assert np.array_equal(inv, ref)
    assert not np.any(np.signbit(inv)) and not np.any(np.signbit(ref))
    # and each matrix alone, as a single run packs it
    for k in range(min(len(m), 5)):
        assert np.array_equal(inv[k], np.linalg.inv(m[k]))
        assert np.array_equal(symmetric3.eigvalsh(m[k:k + 1])[0], np.linalg.eigvalsh(m[k]))


def test_full_stacks_take_lapack():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(50, 3, 3))
    m = a @ np.transpose(a, (0, 2, 1)) + 3.0 * np.eye(3)
    assert symmetric3.diagonal(m) is None
    assert np.array_equal(symmetric3.eigvalsh(m), np.linalg.eigvalsh(m))
    assert np.array_equal(symmetric3.inv(m), np.linalg.inv(m))
    # one matrix with a single off-diagonal entry makes the whole stack a full one
    d = _diagonal_stack(rng.uniform(1, 2, size=(4, 3)))
    d[2, 0, 1] = d[2, 1, 0] = 0.1
    assert symmetric3.diagonal(d) is None
    np.testing.assert_allclose(symmetric3.inv(d) @ d, np.broadcast_to(np.eye(3), d.shape),
                               atol=1e-15)


def test_the_diagonal_is_read_where_the_matrices_are_diagonal():
    d = _diagonal_stack([[3.0, 1.0, 2.0]])
    np.testing.assert_array_equal(symmetric3.diagonal(d), [[3.0, 1.0, 2.0]])
    np.testing.assert_array_equal(symmetric3.eigvalsh(d), [[1.0, 2.0, 3.0]])
    np.testing.assert_array_equal(symmetric3.inv(d), _diagonal_stack([[1 / 3, 1.0, 0.5]]))


@pytest.mark.parametrize("zero", [0.0, -0.0])
def test_signed_zero_off_diagonals_count_as_diagonal(zero):
    d = _diagonal_stack([[4.0, 5.0, 6.0]])
    d[0, 0, 2] = d[0, 2, 0] = zero
    assert symmetric3.diagonal(d) is not None
    assert np.array_equal(symmetric3.inv(d), np.linalg.inv(d))


@pytest.mark.parametrize("d", [[1e-300, 1.0, 1e200], [5e-324, 1.0, 1.0], [0.0, 1.0, 2.0],
                               [-1.0, 2.0, 3.0], [1e150, 1.0, 1.0]])
def test_eigenvalues_outside_the_exact_range_take_lapack(d):
    m = _diagonal_stack(np.array([d]))
    assert np.array_equal(symmetric3.eigvalsh(m), np.linalg.eigvalsh(m))


@pytest.mark.parametrize("d", [[1e-300, 1.0, 1e200], [1e-145, 1.0, 1.0], [1e150, 3.0, 2.0],
                               [10.0, 30.0, 20.0]])
def test_a_batch_packs_the_inverse_mass_matrix_as_a_single_run_does(d):
    """Bit for bit at any scale: ``rigid_body.pack`` (a single run) and ``pack_runs`` (a batch)
    both invert through :func:`symmetric3.inv`, a diagonal as ``1 / d``."""
    from polhode.models import rigid_body as RB

    rng = np.random.default_rng(5)
    a = rng.normal(size=(3, 3))
    full = a @ a.T + 3.0 * np.eye(3)
    for m in (np.diag(d), full):
        single = np.zeros(RB.SIZE)
        RB.pack(m, m, single, 0)
        runs = np.zeros((2, RB.SIZE))
        RB.pack_runs(np.stack([m, m]), np.stack([m, m]), runs, 0)
        assert np.array_equal(runs[0], single) and np.array_equal(runs[1], single)
    inv = symmetric3.inv(_diagonal_stack(np.array([d])))[0]
    assert np.array_equal(inv, np.diag(1.0 / np.array(d)))
