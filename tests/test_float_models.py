"""Beam chains assembled in float (models.chain.beam_chain_float) against the exact assembly.

The float assembly rounds each exact element entry once and adds at most two of
them per global entry; the conversion of the exact model rounds each exact sum
once.  On a uniform chain both give the same doubles here (the sums are exact
in binary), which is what is checked (==); the float path on either model must
then give the same numbers.
"""

import numpy as np
import pytest

from antires_sym import Modification
from antires_sym.engines.sparse import SparseModel, SparseReceptance, design_response, modification_response
from antires_sym.errors import InputError, InvalidValueError, UnknownDOFError, UnknownElementError
from antires_sym.methods.appendant import beam
from antires_sym.models.chain import ChainTable, beam_chain, beam_chain_float


@pytest.mark.parametrize("clamped", [True, False])
@pytest.mark.parametrize("load", ["tip", "uniform"])
@pytest.mark.parametrize("mass_model", ["consistent", "lumped"])
def test_same_matrices_as_the_exact_assembly(clamped, load, mass_model):
    for n in (1, 2, 9):
        a = beam_chain_float(n, EI1="2.5e6", L="3.5", m0="0.75", clamped=clamped, load=load, mass_model=mass_model)
        s = beam_chain(n, EI1="2.5e6", L="3.5", m0="0.75", clamped=clamped, load=load, mass_model=mass_model)
        b = SparseModel.from_structure(s)
        assert a.N == s.N and a.K.format == "csc"
        assert abs(a.K - b.K).max() == 0 and abs(a.M - b.M).max() == 0 and np.array_equal(a.f, b.f)
        t = a.structure
        assert isinstance(t, ChainTable)
        assert [t.element(k) for k in range(1, n + 1)] == list(s.elements)
        assert list(t.labels) == list(s.labels) and len(t.elements) == n
        assert t.modification_matrix((1,), "stiffness") == s.modification_matrix((1,), "stiffness")


def test_float_path_on_the_float_model():
    n = 120
    a, s = beam_chain_float(n), beam_chain(n)
    mod = Modification((60, 61))
    ra = modification_response(SparseReceptance(a, 60), mod)
    rb = modification_response(SparseReceptance(s, 60), mod)
    assert np.array_equal(ra.Delta, rb.Delta) and np.array_equal(ra.g, rb.g)
    app_a = beam(a.structure, (119, 120), (135, 136), 4, "3e6", 1, length=32)
    app_b = beam(s, (119, 120), (135, 136), 4, "3e6", 1)
    assert app_a == app_b  # the length given is the host's distance between the nodes
    d3a = design_response(SparseReceptance(a, 60), app_a)
    d3b = design_response(SparseReceptance(s, 60), app_b)
    assert np.array_equal(d3a.g, d3b.g)


def test_bad_input():
    t = beam_chain_float(4).structure
    with pytest.raises(UnknownElementError, match="elements: 1..4"):
        t.element(5)
    with pytest.raises(UnknownDOFError):
        t.dof_index(9)
    with pytest.raises(InvalidValueError):
        beam_chain_float(0)
    with pytest.raises(InvalidValueError):
        beam_chain_float(3, L=-1)
    with pytest.raises(InputError, match="load"):
        beam_chain_float(3, load="point")
