"""The banded exact solver: equal (==) to flint's dense solve; pivoting, reordering, singularity, limits."""

import random

import flint
import pytest
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym import Modification, Receptance
from antires_sym.engines import banded
from antires_sym.errors import ResonanceError, WorkLimitError
from antires_sym.impedance import impedance
from antires_sym.models.chain import beam_chain


def dense_solve(Z, B):
    A = flint.fmpq_mat(Z.shape[0], Z.shape[1])
    for i, row in enumerate(Z.to_Matrix().tolist()):
        for j, v in enumerate(row):
            if v:
                A[i, j] = flint.fmpq(int(v.p), int(v.q))
    Bm = flint.fmpq_mat(B.shape[0], B.shape[1])
    for i, row in enumerate(B.to_Matrix().tolist()):
        for j, v in enumerate(row):
            if v:
                Bm[i, j] = flint.fmpq(int(v.p), int(v.q))
    return A.solve(Bm)


def random_banded(N, half, rng, zero_diagonal=0.3):
    rows = {}
    for i in range(N):
        for j in range(i, min(N, i + half + 1)):
            if i == j and rng.random() < zero_diagonal:
                continue  # zero pivots force row exchanges
            v = QQ(rng.randint(-9, 9), rng.randint(1, 7))
            if v:
                rows.setdefault(i, {})[j] = v
                rows.setdefault(j, {})[i] = v
    return DomainMatrix(rows, (N, N), QQ)


def rhs(N, m, rng):
    return DomainMatrix({i: {c: QQ(rng.randint(-3, 3), rng.randint(1, 4)) for c in range(m)}
                         for i in rng.sample(range(N), 5)}, (N, m), QQ)


def as_fmpq(X):
    return X.to_dfm().rep


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_banded_equals_dense(seed):
    rng = random.Random(seed)
    Z, B = random_banded(60, 3, rng), rhs(60, 3, rng)
    assert as_fmpq(banded.solve_banded(Z, B)) == dense_solve(Z, B)


def test_banded_after_reordering():
    # a chain numbered in a scrambled order: the band is found again by reverse Cuthill-McKee
    rng = random.Random(5)
    Z = random_banded(50, 2, rng, zero_diagonal=0.0)
    perm = list(range(50))
    rng.shuffle(perm)
    rows = Z.to_sdm()
    Zp = DomainMatrix({perm[i]: {perm[j]: v for j, v in r.items()} for i, r in rows.items()}, (50, 50), QQ)
    natural = banded._bands(banded._rows(Zp))
    order, bands = banded._ordering(banded._rows(Zp))
    assert order is not None and max(bands) < max(natural)
    B = rhs(50, 2, rng)
    assert as_fmpq(banded.solve_banded(Zp, B)) == dense_solve(Zp, B)


def test_exact_engines_reorder_without_scipy():
    # the band ordering was SciPy's reverse_cuthill_mckee (its import ~0.25 s a process); the banded and
    # multimodular engines on the helicopter (wide natural band: reordered) now load no SciPy
    import subprocess
    import sys

    code = ("import sys; from antires_sym import Modification; from antires_sym.models import helicopter; "
            "s = helicopter(); m = Modification((12, 19)); "
            "a = m.response(s, 60, engine='banded', dofs=[31]); "
            "b = m.response(s, 60, engine='multimodular', dofs=[31]); "
            "print(a.g[30] == b.g[30], 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["True", "False"]


def test_singular_is_resonance():
    Z = DomainMatrix({0: {0: QQ(1), 1: QQ(1)}, 1: {0: QQ(1), 1: QQ(1)}, 2: {2: QQ(1)}}, (3, 3), QQ)
    with pytest.raises(ResonanceError, match="my Z is singular"):
        banded.solve_banded(Z, DomainMatrix({0: {0: QQ(1)}}, (3, 1), QQ), what="my Z")


def test_receptance_of_a_long_chain_is_banded_and_exact():
    s = beam_chain(70)  # N = 140 >= BANDED_MIN_N
    Z = impedance(s, 60)
    assert banded.use_banded(Z)
    msgs = []
    rc = Receptance(s, 60, report=msgs.append)
    rc.prepare([69, 70, 139])
    assert rc.estimate.method == "banded" and (rc.estimate.lower, rc.estimate.upper) == (3, 3)
    assert msgs and "N = 140" in msgs[0] and "digits" in msgs[0]
    E = DomainMatrix({68: {0: QQ(1)}, 69: {1: QQ(1)}, 138: {2: QQ(1)}}, (140, 3), QQ)
    B = s.f.hstack(E)
    X = dense_solve(Z, B)
    got = rc.response().hstack(rc.columns([69, 70, 139]))
    assert as_fmpq(got) == X
    # Method 1 on top: the same polynomials as with the dense solve of a short chain is checked
    # elsewhere; here the receptance columns are equal, so Method 1 is unchanged by construction
    r = Modification((35, 36)).response(s, 60, receptance=rc)
    assert r.rank == 4


def test_estimate_and_limit():
    s = beam_chain(100)
    Z = impedance(s, 60)
    e = banded.estimate(Z, 9)
    assert (e.N, e.columns, e.method) == (200, 9, "banded")
    assert e.det_digits > 100 * e.entry_digits // 2  # digit growth: ~ N x entry digits / 2
    with pytest.raises(WorkLimitError, match="above the limit of 0.01 MB"):
        Receptance(s, 60, max_megabytes=0.01).response()
    with pytest.raises(WorkLimitError):
        banded.check(Z, 9, 0.01)
    assert banded.check(Z, 9, float("inf")).megabytes == e.megabytes
    # the memory estimate is the solve's peak: the exact result times the working set measured per method
    result = 2 * e.N * e.columns * e.det_digits * banded._BYTES_PER_DIGIT / 1e6
    assert e.megabytes == pytest.approx(banded._PEAK_OVER_RESULT["banded"] * result)
    assert e.with_method("dense").megabytes == pytest.approx(banded._PEAK_OVER_RESULT["dense"] * result)
    assert e.with_method("dense").with_method("banded").megabytes == pytest.approx(e.megabytes)


def test_zero_pivots_exchange_rows():
    # tridiagonal with a zero diagonal: every other pivot is zero, only row exchanges get through
    N = 40
    rows = {}
    for i in range(N - 1):
        v = QQ(i + 2, 3)
        rows.setdefault(i, {})[i + 1] = v
        rows.setdefault(i + 1, {})[i] = v
    Z = DomainMatrix(rows, (N, N), QQ)
    B = DomainMatrix({0: {0: QQ(1)}, N - 1: {1: QQ(-2, 5)}}, (N, 2), QQ)
    assert as_fmpq(banded.solve_banded(Z, B)) == dense_solve(Z, B)


def test_damped_large_model_uses_the_dense_path_with_an_estimate():
    # Z over QQ_I: the banded solver is QQ only; the estimate bounds the modulus from both parts
    from antires_sym import fe
    from antires_sym.models.chain import sparse_matrix

    s = beam_chain(62)
    s2 = s.with_damping(sparse_matrix(s.N, [([s.N - 2], [[fe.as_rational("0.5")]])]))
    Z = impedance(s2, 60)
    e, e0 = banded.estimate(Z, 3), banded.estimate(impedance(s, 60), 3)
    assert Z.domain.is_QQ_I and e.method == "dense" and e0.method == "banded"
    assert e.megabytes == pytest.approx(2 * e0.with_method("dense").megabytes, rel=0.05)  # re and im, same solver
    rc = Receptance(s2, 60)
    x = rc.response()
    assert x.domain.is_QQ_I and rc.estimate.method == "dense"
    assert (Z * x).to_Matrix() == s2.f.convert_to(Z.domain).to_Matrix()  # the exact solution
