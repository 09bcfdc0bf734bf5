"""Impedance and receptance: exact vs float, only the needed columns, resonance errors."""

import numpy as np
import pytest
from structures import chain
from sympy import QQ, QQ_I, Matrix

from antires_sym.engines import numeric
from antires_sym.errors import InvalidValueError, ResonanceError
from antires_sym.impedance import Receptance, impedance, impedance_float, receptance_columns_float, receptance_matrix
from antires_sym.models import helicopter


def rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def test_exact_impedance_is_k_minus_w2m(heli):
    Z = impedance(heli, 60)
    assert Z.domain == QQ
    assert Z.to_Matrix() == heli.K.to_Matrix() - 3600 * heli.M.to_Matrix()


def test_receptance_columns_solve_z(heli):
    Rc = Receptance(heli, 60)
    x0, cols = Rc.response(), Rc.columns([31, 25, 26])
    Z = impedance(heli, 60).to_Matrix()
    assert Z * x0.to_Matrix() == heli.f.to_Matrix()
    E = Matrix.zeros(44, 3)
    for c, d in enumerate([31, 25, 26]):
        E[d - 1, c] = 1
    assert Z * cols.to_Matrix() == E
    assert Rc.solves == 4  # n + 1 right-hand sides, never the full inverse
    Rc.columns([25, 26])
    assert Rc.solves == 4  # cached


def test_full_receptance_only_on_request(heli):
    R = receptance_matrix(heli, 60).to_Matrix()
    Rc = Receptance(heli, 60)
    assert R[:, 30] == Rc.columns([31]).to_Matrix()
    assert R * heli.f.to_Matrix() == Rc.response().to_Matrix()


def test_exact_vs_float_receptance(heli):
    """Float solves agree with the exact ones to ~cond(Z) * eps.

    cond(Z) of the helicopter is ~1e17 from the 1e10 spring alone, but the
    error is not uniform: the rows that matter are accurate to ~1e-9.
    """
    Rc = Receptance(heli, 60)
    dofs = [25, 26, 27, 28, 39, 40, 41, 42]
    x0 = np.array(Rc.response().to_Matrix(), dtype=float)[:, 0]
    cols = np.array(Rc.columns(dofs).to_Matrix(), dtype=float)
    x0f, colsf = receptance_columns_float(heli, 60, dofs)
    assert rel(x0f, x0) < 1e-6
    assert rel(colsf, cols) < 1e-6
    # and the independent oracle's impedance is the same matrix
    assert np.array_equal(numeric.impedance(heli, 60), impedance_float(heli, 60))


def test_damped_impedance_is_gaussian_rational():
    s = helicopter(damping=True)
    Z = impedance(s, 60)
    assert Z.domain == QQ_I
    Rc = Receptance(s, 60)
    x0 = Rc.response()
    assert (Z * x0).to_Matrix() == s.f.to_Matrix()
    x0f = np.linalg.solve(numeric.impedance(s, 60), np.array(s.f.to_Matrix(), dtype=float)[:, 0])
    xe = np.array([complex(v) for v in x0.to_Matrix()])
    assert rel(x0f, xe) < 1e-6
    assert np.any(np.abs(xe.imag) > 0)


def test_resonance_is_a_named_error():
    s = chain([4], [1])  # omega^2 = k/m = 4
    with pytest.raises(ResonanceError, match="singular"):
        Receptance(s, 2).response()
    with pytest.raises(ResonanceError):
        receptance_columns_float(s, 2, [1])
    assert Receptance(s, 3).response().to_Matrix()[0] == QQ(1, 4 - 9)


@pytest.mark.parametrize("w", ["nan", "-60", 0, "abc"])
def test_bad_frequency(heli, w):
    with pytest.raises(InvalidValueError):
        impedance(heli, w)
