"""antires_sym.zeros: exact zeros and poles of x_k(w), against independent constructions.

Exact results are compared with ==: against exact solves of Z(w) x = f at rational w (a different
algorithm: elimination, not determinants and interpolation), against the characteristic polynomial
of the structure with DOF k grounded (the constrained-eigenvalue theorem, through M^-1 K and
charpoly), against closed forms.  The float routes (the bordered pencil in lambda, and
python-control / Slycot's transmission zeros of the state-space form) are held to their own
first-order error bounds, and must find exactly the antiresonances plus the cancelled pairs.
"""

from fractions import Fraction

import control  # the `control` extra is part of `test`: CI installs it, so this import never skips
import mpmath
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from strategies import examples, frequencies, structures
from structures import chain
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym import zeros
from antires_sym.engines import pencil
from antires_sym.errors import InputError, InvalidValueError, ResonanceError, UnknownDOFError
from antires_sym.impedance import Receptance
from antires_sym.methods.appendant import absorber, assemble_coupled, characteristic_polynomial
from antires_sym.model import Structure
from antires_sym.models import helicopter
from antires_sym.models.chain import beam_chain
from antires_sym.roots import isolate, to_flint
from antires_sym.testing import check_frequencies

EPS = np.finfo(float).eps


def monic(p):
    f = to_flint(p)
    return f / f.leading_coefficient()


def exact_solve(s, w, input=None):
    """x(w) by exact elimination (impedance.solve: flint fmpq_mat or SymPy lu_solve), no determinants."""
    if input is None:
        return [row[0] for row in Receptance(s, w).response().to_list()]
    return [row[0] for row in Receptance(s, w).columns([input]).to_list()]


# -- closed forms --------------------------------------------------------------------------------

def test_two_masses_closed_form():
    # m1 = 2, m2 = 1, k1 = 1000 (ground), k2 = 400, load on mass 1:
    # x_1 = (400 - lambda) / (2 lambda^2 - 2200 lambda + 400000), x_2 = 400 / (same)
    s = chain(["1000", "400"], ["2", "1"])
    x1, x2 = zeros.response(s, 1), zeros.response(s, 2)
    assert x1.numerator.all_coeffs() == [QQ(-1, 2), 200] and x1.denominator.all_coeffs() == [1, -1100, 200000]
    assert x2.numerator.all_coeffs() == [200] and x1.cancelled.all_coeffs() == [1]
    sp = x1.spectrum(dps=20)
    assert [f.w for f in sp.antiresonances] == ["20.000000000000000000"]
    assert sp.antiresonances[0].root.exact == 400 and sp.antiresonances[0].radius == 0
    # poles: lambda = 550 -+ sqrt(102500) = 550 -+ 50 sqrt(41)
    with mpmath.workdps(40):
        lam = [550 - 50 * mpmath.sqrt(41), 550 + 50 * mpmath.sqrt(41)]
        assert [f.w for f in sp.poles] == [mpmath.nstr(mpmath.sqrt(v), 20, strip_zeros=False) for v in lam]
    assert zeros.determinant(s).all_coeffs() == [2, -2200, 400000]


def test_exact_value_equals_an_exact_solve(heli):
    x = zeros.response(heli, 31)
    for w in ("60", "52", "96.59", "3/7", "1000"):
        assert x.at(w) == exact_solve(heli, w)[30]
    n, d = x.full()
    assert monic(d) == monic(zeros.determinant(heli))
    with pytest.raises(ResonanceError):  # w = 1 is the natural frequency of one mass on one spring
        zeros.response(chain(["1"], ["1"]), 1).at(1)


@given(s=structures(max_n=5), w=frequencies, data=st.data())
@examples(40)
def test_random_structures_exact(s, w, data):
    k = data.draw(st.integers(1, s.N))
    j = data.draw(st.one_of(st.none(), st.integers(1, s.N)))
    x = zeros.response(s, k, input=j)
    try:
        ref = exact_solve(s, w, j)[k - 1]
    except ResonanceError:  # Z(w) is singular: w^2 is a pole of x_k, or a cancelled pair (x_k stays finite)
        n, d = x.full()
        assert d.eval(w * w) == 0
        if x.cancelled.eval(w * w) == 0 and x.denominator.eval(w * w) != 0:
            assert x.at(w) == x.numerator.eval(w * w) / x.denominator.eval(w * w)
        else:
            with pytest.raises(ResonanceError):
                x.at(w)
        return
    assert x.at(w) == ref
    # the transfer receptance is symmetric: R[k, j] == R[j, k], exactly
    if j is not None:
        y = zeros.response(s, j, input=k)
        assert (y.numerator, y.denominator) == (x.numerator, x.denominator)
    # cancellation is exact and complete: numerator and denominator coprime, the cancelled factor divides Delta
    num, den, c = (to_flint(p) for p in (x.numerator, x.denominator, x.cancelled))
    if not x.identically_zero:  # (x_k = 0 is reported as 0 / 1)
        assert num.gcd(den).degree() == 0
        assert monic(zeros.determinant(s)) == den * c


# -- the constrained-eigenvalue theorem and interlacing ---------------------------------------------

def driving_point_checks(s, k):
    """N_kk * c = char. polynomial of s with DOF k grounded; Delta = char. polynomial of s; interlacing."""
    x = zeros.response(s, k, input=k)
    N, D = x.full()
    assert monic(N) == to_flint(characteristic_polynomial(zeros.grounded(s, k)))
    assert monic(D) == to_flint(characteristic_polynomial(s))
    # after cancellation poles p and zeros z of R[k, k] interlace strictly: p1 < z1 < p2 < ... < z_{n-1} < p_n,
    # all simple.  Decided exactly: the roots of num * den are isolated and sorted exactly, and each is
    # attributed to num or den by exact divisibility of its irreducible factor.
    num, den = to_flint(x.numerator), to_flint(x.denominator)
    seq = []
    for r in isolate(num * den, 10):
        assert r.is_real and r.multiplicity == 1
        seq.append("z" if num % r.factor == 0 else "p")
    assert seq == ["p"] + ["z", "p"] * (len(seq) // 2), seq
    return x


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_spring_mass_chains(n):
    ks = [str(Fraction(3 + i, 2 + i % 3)) for i in range(n)]
    ms = [str(Fraction(1 + (i * 7) % 5, 3)) for i in range(n)]
    s = chain(ks, ms)
    for k in range(1, n + 1):
        driving_point_checks(s, k)


@pytest.mark.parametrize("clamped", [True, False])
def test_beam_chains(clamped):
    s = beam_chain(3, EI1="1/3", L=2, m0="3/4", clamped=clamped)
    for k in range(1, s.N + 1):
        x = driving_point_checks(s, k)
        if not clamped:  # free-free: lambda = 0 (the rigid-body modes) is a pole of every driving point, named
            pole = x.spectrum(dps=10).poles[0]
            assert pole.rigid and pole.name() == "rigid-body mode"


@given(s=structures(max_n=5), data=st.data())
@examples(40)
def test_random_driving_points(s, data):
    driving_point_checks(s, data.draw(st.integers(1, s.N)))


def test_helicopter_driving_point_31(heli):
    driving_point_checks(heli, 31)


def test_grounded_model_numbered_by_its_dof():
    # a user model whose labels are its DOF numbers ("1" .. "4"): grounding DOF 2 shifts DOF 3, 4 down to 2, 3,
    # where "3" would name DOF 2 and number 3 another DOF -- Structure refused that ("ambiguous") before the fix
    from dataclasses import replace

    s = replace(chain(["5", "3", "2", "7"], ["1", "2", "1", "3"], load=[1, 0, 1, 0]), labels=("1", "2", "3", "4"))
    g = zeros.grounded(s, 2)
    assert g.labels == ("DOF 1", "DOF 3", "DOF 4")
    assert [g.dof_number(lab) for lab in ("DOF 1", "DOF 3", "DOF 4")] == [1, 2, 3]
    assert g.K.to_Matrix() == s.K.extract([0, 2, 3], [0, 2, 3]).to_Matrix()
    driving_point_checks(s, 2)
    # labels that are names, not numbers, travel unchanged; a renamed label never takes a name already used
    named = replace(s, labels=("hub", "DOF 3", "3", "tip"))
    assert zeros.grounded(named, 1).labels == ("DOF 3", "DOF 3'", "tip")


# -- the helicopter ----------------------------------------------------------------------------------

def test_helicopter_dof_31(heli):
    x = zeros.response(heli, 31)
    assert (x.numerator.degree(), x.denominator.degree(), x.cancelled.degree()) == (20, 22, 22)
    sp = x.spectrum(dps=30)
    # every cancelled pair is a natural frequency of the helicopter, never an antiresonance
    D = to_flint(zeros.determinant(heli))
    assert all(D % f.root.factor == 0 for f in sp.cancelled)
    assert not any(D % f.root.factor == 0 for f in sp.antiresonances)
    # the rigid pitch of the fuselage (not excited by the symmetric load) and the rotor's 1/rev mode cancel
    assert sp.cancelled[0].rigid and sp.cancelled[0].name() == "rigid-body mode"
    assert sp.cancelled[1].root.exact == 900 and sp.cancelled[1].w == "30." + "0" * 28
    assert sp.poles[0].rigid  # heave
    assert len(sp.antiresonances) == 19 and len(sp.other_zeros) == 1
    near = [f for f in sp.antiresonances if 50 < float(f) < 100]
    assert [f.w.text[:12] for f in near] == ["52.030286914", "77.885660972", "96.594912266"]
    # each is a sign change of the exact response (exact values at rationals on either side)
    for f in near:
        lo_, hi_ = f.w_enclosure.lower(), f.w_enclosure.upper()
        a = x.at(QQ(*_ratio(lo_)) - QQ(1, 10**25))
        b = x.at(QQ(*_ratio(hi_)) + QQ(1, 10**25))
        assert a * b < 0
    # DOF 34, the rotation at the plane of symmetry, never moves
    assert zeros.response(heli, 34).identically_zero


def _ratio(arb):
    man, exp = arb.man_exp()
    man, exp = int(man), int(exp)
    return (man * 2**exp, 1) if exp >= 0 else (man, 2**-exp)


def test_range_is_decided_exactly():
    s = chain(["1000", "400"], ["2", "1"])
    x = zeros.response(s, 1)
    assert len(x.antiresonances(lo=20, hi=20)) == 1          # w = 20 exactly, both ends included
    assert len(x.antiresonances(lo="20.0000000000000000000001")) == 0
    assert len(x.antiresonances(hi="19.9999999999999999999999")) == 0
    with pytest.raises(InvalidValueError):
        x.spectrum(lo=6, hi=5)
    with pytest.raises(InvalidValueError):
        x.spectrum(lo=-1)


def test_correctly_rounded_text(heli):
    # the printed w and Hz are the true values rounded to dps digits: compare with 80-digit values
    x = zeros.response(heli, 31)
    for dps in (3, 8, 17):
        sp = x.spectrum(dps=dps, hi=300)
        for f in list(sp.antiresonances) + list(sp.poles):
            if f.rigid:
                continue
            r = f.root if f.root.dps >= 90 else __import__("antires_sym.roots", fromlist=["refine"]).refine(f.root, 90)
            with mpmath.workdps(90):
                wv = mpmath.sqrt(r.value)
                want_w = mpmath.nstr(wv, dps, min_fixed=-4, max_fixed=dps, strip_zeros=False).rstrip(".")
                want_hz = mpmath.nstr(wv / (2 * mpmath.pi), dps, min_fixed=-4, max_fixed=dps,
                                      strip_zeros=False).rstrip(".")
                assert f.w == want_w and f.hz == want_hz
                assert abs(mpmath.mpf(f.w) - wv) <= f.radius and abs(mpmath.mpf(f.hz) - wv / (2 * mpmath.pi)) \
                    <= f.hz_radius


def _reference_round_sig(q, dps):
    """The rounding as it was written before it moved to python-flint integers (Fractions, round half to even)."""
    if q == 0:
        return Fraction(0)
    a = abs(q)
    e = len(str(a.numerator)) - len(str(a.denominator))
    while Fraction(10) ** e > a:
        e -= 1
    while Fraction(10) ** (e + 1) <= a:
        e += 1
    unit = Fraction(10) ** (e + 1 - dps)
    n = round(a / unit)
    return (n * unit) if q > 0 else -(n * unit)


_rationals = st.builds(lambda m, e, d: Fraction(m) * Fraction(10) ** e / d,
                       st.integers(-10**40, 10**40), st.integers(-30, 30), st.integers(1, 10**6))


@given(q=_rationals, dps=st.integers(1, 40))
@examples(300)
def test_integer_rounding_and_text_equal_the_fraction_and_mpmath_ones(q, dps):
    # _round_sig (fmpq, integer arithmetic) == the Fraction version; _text == roots._fmt_rational (mpmath's nstr)
    import flint

    from antires_sym.roots import _fmt_rational
    from antires_sym.zeros import frequencies as fq

    fm = flint.fmpq(q.numerator, q.denominator)
    r = _reference_round_sig(q, dps)
    assert fq._round_sig(fm, dps) == flint.fmpq(r.numerator, r.denominator)
    assert fq._text(fq._round_sig(fm, dps), dps) == _fmt_rational(QQ(r.numerator, r.denominator), dps)
    up = fq._round_up(abs(fm), 2)
    assert up >= abs(fm) and fq._round_sig(up, 2) == up
    ties = Fraction(25, 10) * Fraction(10) ** (q.numerator % 7)  # exact halves round to even
    assert fq._round_sig(flint.fmpq(ties.numerator, ties.denominator), 1) == \
        flint.fmpq(_reference_round_sig(ties, 1).numerator, _reference_round_sig(ties, 1).denominator)


def test_multiplicities_and_static_zero():
    # two identical, uncoupled masses, load on both: the double natural frequency appears once in x_1
    # (the other mode is cancelled), and a transfer from a DOF with no path gives x identically zero
    M = DomainMatrix([[QQ(1), QQ(0)], [QQ(0), QQ(1)]], (2, 2), QQ)
    K = DomainMatrix([[QQ(4), QQ(0)], [QQ(0), QQ(4)]], (2, 2), QQ)
    s = Structure(M=M, K=K, f=DomainMatrix([[QQ(1)], [QQ(1)]], (2, 1), QQ))
    sp = zeros.response(s, 1).spectrum(dps=5)
    assert [f.w for f in sp.poles] == ["2.0000"] and [f.w for f in sp.cancelled] == ["2.0000"]
    assert zeros.response(s, 1, input=2).identically_zero
    # two free masses on one spring (K singular), load on DOF 1: the rigid-body pole at lambda = 0 is named
    Kf = DomainMatrix([[QQ(1), QQ(-1)], [QQ(-1), QQ(1)]], (2, 2), QQ)
    sf = Structure(M=M, K=Kf, f=DomainMatrix([[QQ(1)], [QQ(0)]], (2, 1), QQ))
    sp = zeros.response(sf, 1).spectrum(dps=5)
    assert sp.poles[0].rigid and [f.w for f in sp.poles] == ["0", "1.4142"]
    assert [f.w for f in sp.antiresonances] == ["1.0000"]


def test_zero_at_no_real_frequency():
    # K = [[2, -3], [-3, 5]] (positive definite), M = I: adj(K - lambda I) = [[5 - lambda, 3], [3, 2 - lambda]],
    # so x_1 has the numerator (5 - lambda) f_1 + 3 f_2: 11 - lambda for f = (1, 2), -4 - lambda for f = (1, -3)
    M = DomainMatrix([[QQ(1), QQ(0)], [QQ(0), QQ(1)]], (2, 2), QQ)
    K = DomainMatrix([[QQ(2), QQ(-3)], [QQ(-3), QQ(5)]], (2, 2), QQ)
    s = Structure(M=M, K=K, f=DomainMatrix([[QQ(1)], [QQ(2)]], (2, 1), QQ))
    assert zeros.response(s, 1).numerator.all_coeffs() == [-1, 11]
    s2 = s.with_load([1, -3])  # a zero at lambda = -4: w = 2i, at no real frequency
    sp = zeros.response(s2, 1).spectrum(dps=6)
    assert sp.antiresonances == () and len(sp.other_zeros) == 1
    assert sp.other_zeros[0].lam_text == "-4.00000" and sp.other_zeros[0].w == "0 + 2.00000j"


# -- damped ------------------------------------------------------------------------------------------

def test_damped_value_equals_an_exact_solve():
    s = chain(["1000", "400"], ["2", "1"])
    C = DomainMatrix([[QQ(3), QQ(-1)], [QQ(-1), QQ(1)]], (2, 2), QQ)
    sd = s.with_damping(C)
    x = zeros.response(sd, 2)
    assert x.damped and x.numerator.degree() == 1  # N_2 = 400 + s (the damper between the masses)
    for w in ("1/3", "20", "37"):
        assert x.at(w) == exact_solve(sd, w)[1]
    re, im = x.numerator_w  # (400 + i w) / det M, det M = 2 (the denominator is monic)
    assert re.all_coeffs() == [200] and im.all_coeffs() == [QQ(1, 2), 0]
    assert x.spectrum(dps=8).antiresonances == ()


def test_damped_helicopter_keeps_the_fuselage_zeros(heli):
    # the rotor damping cannot reach the fuselage: x_31 = 0 exactly where the fuselage transfer vanishes
    und = zeros.response(heli, 31).spectrum(dps=20, hi=100)
    dam = zeros.response(helicopter(damping=True), 31).spectrum(dps=20, hi=100)
    kept = [f.w for f in dam.antiresonances]
    assert kept == ["23.671432870264166569", "77.885660972434271740"]
    assert set(kept) < {f.w for f in und.antiresonances}
    # ... while the rotor's own zeros (52.03, 96.59) move off the axis
    assert any(abs(complex(f.w.replace(" ", "")) - 50.02 - 14.11j) < 0.01 for f in dam.other_zeros)


# -- the float routes -------------------------------------------------------------------------------

def state_space(s, dof, input=None):
    """(A, B, C, D) of M x'' + K x = f u, y = x_dof, in float (needs M invertible)."""
    N = s.N
    K = np.array(s.K.to_Matrix(), dtype=float)
    M = np.array(s.M.to_Matrix(), dtype=float)
    f = np.array(s.f.to_Matrix(), dtype=float)[:, 0] if input is None else np.eye(N)[input - 1]
    Mi = np.linalg.solve(M, np.column_stack([K, f]))
    A = np.block([[np.zeros((N, N)), np.eye(N)], [-Mi[:, :N], np.zeros((N, N))]])
    B = np.concatenate([np.zeros(N), Mi[:, N]])[:, None]
    Cm = np.zeros((1, 2 * N))
    Cm[0, dof - 1] = 1.0
    return A, B, Cm, np.zeros((1, 1)), np.linalg.cond(M)


def rosenbrock_estimates(A, B, C, D, zs, cond_M):
    """First-order error bounds of the transmission zeros s of (A, B, C, D) as eigenvalues of the
    system pencil P(s) = [[A - s I, B], [C, D]] (what AB08ND reduces and QZ solves).

    A backward perturbation E of P (||E|| <~ eps ||[A B; C D]||, plus the rounding of M^-1 K that
    forms A: eps cond(M) ||A||) moves a simple zero by |u^H E v| / |u^H F v| <= ||E|| / |u^H F v|,
    with u, v the unit left and right null vectors of P(s) (two steps of inverse iteration at the
    float zero) and F = diag(I, 0) the pencil's s-part.  That bound is the estimate."""
    n = A.shape[0]
    P0 = np.block([[A, B], [C, D]]).astype(complex)
    F = np.zeros_like(P0)
    F[:n, :n] = np.eye(n)
    scale = EPS * (np.linalg.norm(P0, 2) + cond_M * np.linalg.norm(A, 2))
    rng = np.random.default_rng(7)
    out = []
    for z in zs:
        P = P0 - z * F
        u = v = rng.standard_normal(P.shape[0]) + 0j
        try:
            for _ in range(2):
                v = np.linalg.solve(P, v)
                v /= np.linalg.norm(v)
                u = np.linalg.solve(P.conj().T, u)
                u /= np.linalg.norm(u)
        except np.linalg.LinAlgError:  # P(z) exactly singular in float: its singular vectors
            U, _, Vh = np.linalg.svd(P)
            u, v = U[:, -1], Vh[-1].conj()
        out.append(scale / max(abs(u.conj() @ F @ v), EPS))
    return np.array(out)


def float_routes_agree(s, dof, input=None):
    x = zeros.response(s, dof, input=input)
    pr = pencil.frequencies(s, dof, input=input)
    check_frequencies(s, dof, pr.finite, pr.errors, input=input, response=x).assert_ok()
    A, B, C, D, cm = state_space(s, dof, input)
    zs = control.zeros(control.ss(A, B, C, D))
    check_frequencies(s, dof, zs, rosenbrock_estimates(A, B, C, D, zs, cm), input=input, variable="s",
                      response=x).assert_ok()
    # the counts: each route finds deg N_k zeros, i.e. the antiresonances and the cancelled pairs
    n, _ = x.full()
    assert len(pr.finite) == n.degree() and len(zs) == 2 * n.degree()
    return x


def test_float_routes_on_the_helicopter(heli):
    x = float_routes_agree(heli, 31)
    assert x.cancelled.degree() == 22  # 22 of the 42 float zeros of each route are cancelled pairs


@pytest.mark.parametrize("dof, input", [(1, None), (2, None), (3, 1), (6, 2)])
def test_float_routes_on_a_beam(dof, input):
    float_routes_agree(beam_chain(3, EI1="1/3", L=2, m0="3/4"), dof, input)


@given(s=structures(max_n=5), data=st.data())
@examples(30)
def test_float_routes_on_random_structures(s, data):
    k = data.draw(st.integers(1, s.N))
    x = zeros.response(s, k)
    n, _ = x.full()
    if x.identically_zero or any(r.multiplicity > 1 for r in isolate(n, 5)):
        return  # a multiple zero moves like eps^(1/m): first-order bounds do not apply to it
    float_routes_agree(s, k)


def test_coupled_structure_absorber(heli):
    # Method 2's coupled structure: an absorber tuned to k/m = 60^2 on DOF 33 makes w = 60 an exact zero of x_33
    sc = assemble_coupled(heli, [absorber(33, k=3600, m=1)])
    x = float_routes_agree(sc, 33)
    first = x.antiresonances(dps=10, lo=59, hi=61)[0]
    assert first.w == "60.00000000" and first.root.exact == 3600


def test_the_float_check_can_fail(heli):
    # the cross-check is not vacuous: a lost cancelled pair, or one zero moved by 1e-4 (relative; its tolerance
    # there is 440 x the pencil's first-order bound, 8e-6 relative: the 1e10 hub spring dominates ||A||), fails
    x = zeros.response(heli, 31)
    pr = pencil.frequencies(heli, 31)
    assert check_frequencies(heli, 31, pr.finite, pr.errors, response=x).ok
    c = 900.0  # the cancelled pair at w = 30 rad/s
    i = int(np.argmin(np.abs(pr.finite - c)))
    lost = np.delete(pr.finite, i), np.delete(pr.errors, i)
    assert not check_frequencies(heli, 31, *lost, response=x).ok
    j = int(np.argmin(np.abs(pr.finite - 52.0302869148 ** 2)))
    moved = pr.finite.copy()
    moved[j] *= 1 + 1e-4
    report = check_frequencies(heli, 31, moved, pr.errors, response=x)
    assert not report.ok and "2707.15" in str(report.worst.where)


def test_bad_input_is_named():
    s = chain(["1000", "400"], ["2", "1"])
    with pytest.raises(UnknownDOFError, match="DOF 3"):
        zeros.response(s, 3)
    with pytest.raises(UnknownDOFError, match="DOF 0"):
        zeros.response(s, 1, input=0)
    with pytest.raises(InputError, match="Structure"):
        zeros.response("helicopter", 1)
    # a DOF with neither mass nor stiffness: det(K - lambda M) = 0 for every lambda
    M = DomainMatrix([[QQ(1), QQ(0)], [QQ(0), QQ(0)]], (2, 2), QQ)
    K = DomainMatrix([[QQ(1), QQ(0)], [QQ(0), QQ(0)]], (2, 2), QQ)
    mech = Structure(M=M, K=K, f=DomainMatrix([[QQ(1)], [QQ(0)]], (2, 1), QQ), name="mechanism")
    with pytest.raises(InputError, match="identically zero for mechanism"):
        zeros.response(mech, 1)
    with pytest.raises(InvalidValueError):
        zeros.response(s, 1).spectrum(lo="nan")


def _damped_chain():
    s = beam_chain(14)
    return s.with_damping(s.K * QQ(1, 1000) + s.M * QQ(1, 10))  # Rayleigh damping: x_k over QQ_I


@pytest.mark.parametrize("make, dof", [(lambda: beam_chain(14), 27), (lambda: beam_chain(14, clamped=False), 1),
                                       (_damped_chain, 13)])
def test_banded_and_dense_routes_agree(make, dof):
    # one elimination over ZZ[lambda] (ZZ[s] when damped) in the band, against determinants at rank M + 1
    # (N + rank M) points and interpolation: equal polynomials
    s = make()
    b, d = (zeros.response(s, dof, method=m) for m in ("banded", "dense"))
    assert (b.numerator, b.denominator, b.cancelled) == (d.numerator, d.denominator, d.cancelled)
    assert zeros.response(s, dof).pencil.method == "banded"  # N >= 24, half-bandwidth 3: the default
    if not s.damped:  # M invertible (consistent beam mass): the characteristic polynomial route too
        c = zeros.response(s, dof, method="charpoly")
        assert (c.numerator, c.denominator, c.cancelled) == (d.numerator, d.denominator, d.cancelled)


@given(s=structures(max_n=5), data=st.data())
@examples(20)
def test_routes_agree_on_random_structures(s, data):
    k = data.draw(st.integers(1, s.N))
    j = data.draw(st.one_of(st.none(), st.integers(1, s.N)))
    b, d = (zeros.response(s, k, input=j, method=m) for m in ("banded", "dense"))
    assert (b.numerator, b.denominator, b.cancelled) == (d.numerator, d.denominator, d.cancelled)
    if not s.damped and s.M.rank() == s.N:
        c = zeros.response(s, k, input=j, method="charpoly")
        assert (c.numerator, c.denominator, c.cancelled) == (d.numerator, d.denominator, d.cancelled)
    else:
        with pytest.raises(InputError, match="charpoly"):
            zeros.response(s, k, method="charpoly")


def test_charpoly_route_is_the_default_for_a_compact_model(heli):
    # the helicopter: wide band, M invertible; the pencil is shared by three DOF, Delta computed once
    x31 = zeros.response(heli, 31)
    assert x31.pencil.method == "charpoly"
    for dof in (31, 33, 35):
        shared = zeros.response(heli, dof, pencil=x31.pencil)
        d = zeros.response(heli, dof, method="dense")
        assert (shared.numerator, shared.denominator, shared.cancelled) == (d.numerator, d.denominator, d.cancelled)
    with pytest.raises(InputError, match="charpoly"):  # damped: the route does not apply
        zeros.response(helicopter(damping=True), 31, method="charpoly")
    with pytest.raises(InputError, match="unknown method"):
        zeros.response(heli, 31, method="qr")


def _lemma_and_expansion(s, column, ks=None):
    """The numerators for ``column`` (of DOF ks, 0-based; default all) by the determinant lemma and by the
    adjugate's expansion."""
    from antires_sym.zeros import charpoly as route

    ks = range(s.N) if ks is None else ks
    p = zeros._Pencil(s, method="charpoly")
    Delta = route.charpoly(p)
    lemma = [route.charpoly(p, column, k) - Delta for k in ks]
    expansion = route.adjugate_column(p, tuple(column))
    return lemma, [expansion[k] for k in ks]


def test_adjugate_expansion_equals_the_determinant_lemma(heli):
    # (C2): N_k for every k from one characteristic polynomial and N - 1 products X u, == the lemma's N + 1
    # characteristic polynomials, on the helicopter's load, a unit force at DOF 33, and the helicopter with an absorber
    lemma, expansion = _lemma_and_expansion(heli, zeros._load_column(heli, None)[0])
    assert expansion == lemma and [k + 1 for k, p in enumerate(lemma) if p.is_zero()] == [12, 34]  # plane of symmetry
    for s, column in ((heli, zeros._load_column(heli, 33)[0]),
                      (assemble_coupled(heli, [(absorber(33, 3600, 1), 1)]), [1] + [0] * 44)):
        lemma, expansion = _lemma_and_expansion(s, column, (0, 30, 32, s.N - 1))
        assert expansion == lemma


@given(s=structures(max_n=5), data=st.data())
@examples(20)
def test_adjugate_expansion_on_random_structures(s, data):
    # against the dense route (determinants at points, interpolation), another algorithm altogether
    assume(s.M.rank() == s.N)  # (the strategy puts a point mass on every DOF: always)
    j = data.draw(st.one_of(st.none(), st.integers(1, s.N)))
    column = zeros._load_column(s, j)[0]
    lemma, expansion = _lemma_and_expansion(s, column)
    assert expansion == lemma
    p = zeros._Pencil(s, method="dense")
    assert expansion == [p.numerator(column, k) for k in range(s.N)]


def test_responses_share_one_pencil(heli):
    xs = zeros.responses(heli)
    assert [x.dof for x in xs] == list(range(1, 45)) and len({id(x.pencil) for x in xs}) == 1
    assert xs[0].pencil.estimate(zeros._load_column(heli, None)[0]).seconds == 0.0  # every numerator known
    for k in (1, 31, 34, 44):  # the same responses and the same certified spectra as one DOF at a time
        one = zeros.response(heli, k)
        assert (xs[k - 1].numerator, xs[k - 1].denominator, xs[k - 1].cancelled) == \
            (one.numerator, one.denominator, one.cancelled)
        for dps, lo, hi in ((15, None, None), (30, 20, 100), (6, None, 60)):
            assert xs[k - 1].spectrum(dps, lo, hi).to_dict() == one.spectrum(dps, lo, hi).to_dict()
    some = zeros.responses(heli, [33, "1001:3"] if "1001:3" in heli.labels else [33, 31], input=31)
    assert [x.input for x in some] == [31, 31]
    with pytest.raises(InputError, match="no DOF"):
        zeros.responses(heli, [])
    with pytest.raises(UnknownDOFError):
        zeros.responses(heli, [1, 45])
    with pytest.raises(InputError, match="dofs must be"):
        zeros.responses(heli, 31)


def test_charpoly_route_chooses_the_numerators_by_cost(heli):
    # one DOF of the helicopter: the determinant lemma (the expansion's model costs 3.4 determinants by
    # pencil_det at N = 44); DOF asked one call at a time switch to the expansion once the lemma has spent as
    # much (the fourth DOF); DOF announced (responses) take it at once from four
    from antires_sym.zeros import charpoly as route

    column = tuple(zeros._load_column(heli, None)[0])
    one, expansion = route.costs(heli.N, zeros._Pencil(heli)._digits())
    assert 3 * one < expansion < 4 * one
    p = zeros.response(heli, 31).pencil
    assert "determinant lemma" in p.estimate(column).task and column not in p._solved
    for dof in (33, 35):
        zeros.response(heli, dof, pencil=p)
        assert column not in p._solved
    assert "expansion" in p.estimate(column).task
    zeros.response(heli, 37, pencil=p)
    assert column in p._solved and p.estimate(column).seconds == 0.0
    for count, plan in ((3, "determinant lemma"), (4, "expansion")):
        p = zeros._Pencil(heli)
        p.expect(column, count)
        assert plan in p.estimate(column).task


def test_delta_factors(heli):
    p = zeros.response(heli, 31).pencil
    D = p.delta()
    c = to_flint(zeros.response(heli, 31, pencil=p).cancelled)
    factors = p.delta_factors(c)
    prod = to_flint([1])
    for q, e in factors:
        prod *= q ** e
    assert prod == c / c.leading_coefficient()
    assert p.delta_factors(D * 7) is not None and p.delta_factors(to_flint([1, 1])) is None
    assert p.delta_factors(c * c) is None  # every factor of c is simple in Delta



def _fmpq_charpoly(K, M, column=None, k=None):
    """det(K + column e_k^T - lambda M) over QQ by python-flint's ``fmpq_mat.charpoly`` of M^-1 (K + column e_k^T):
    the route before the modular one (another algorithm for the same polynomial)."""
    import flint

    K = flint.fmpz_mat(K)
    if column is not None:
        for i, v in enumerate(column):
            K[i, k] += v
    return M.solve(K).charpoly() * flint.fmpq(M.det() * (-1) ** K.nrows())


def test_modular_pencil_determinant_equals_the_rational_charpoly(heli):
    # pencil_det (charpoly of M^-1 K modulo primes below 2^62, CRT to Hadamard's bound) == fmpq_mat.charpoly over
    # QQ, for Delta and a bordered numerator: the helicopter, and the helicopter with the paper's Fig. 7 beam at a
    # 15-digit beta (N = 50, coefficients of ~1200 digits: many primes)
    from antires_sym.paper import FIG78_MASS, paper_beam
    from antires_sym.zeros.charpoly import pencil_det

    coupled = assemble_coupled(heli, [(paper_beam(heli, FIG78_MASS), "0.893853305467151")])
    for s in (heli, coupled):
        p = zeros._Pencil(s, method="charpoly")
        column = zeros._load_column(s, None)[0]
        assert pencil_det(p.K, p.M) == _fmpq_charpoly(p.K, p.M)
        K = flint_bordered(p.K, column, 32)
        assert pencil_det(K, p.M) == _fmpq_charpoly(p.K, p.M, column, 32)


def test_pencil_charpoly_reuses_each_primes_solve_and_equals_pencil_det(heli):
    # charpoly(pencil, column, k) keeps +-det M and X = M^-1 K modulo each prime on the pencil and borders X by
    # (M^-1 column) e_k^T: the same polynomial as pencil_det of K + column e_k^T (== fmpq_mat.charpoly), for
    # several DOF of one pencil (the kept residues reused), Delta first or a numerator first
    from antires_sym.paper import FIG78_MASS, paper_beam
    from antires_sym.zeros.charpoly import charpoly, pencil_det

    coupled = assemble_coupled(heli, [(paper_beam(heli, FIG78_MASS), "0.893853305467151")])
    for s, delta_first in ((heli, True), (coupled, False)):
        p = zeros._Pencil(s, method="charpoly")
        column = zeros._load_column(s, None)[0]
        if delta_first:
            assert charpoly(p) == pencil_det(p.K, p.M)
        for k in (30, 32, 34):
            assert charpoly(p, column, k) == pencil_det(flint_bordered(p.K, column, k), p.M)
        assert p._modular and charpoly(p) == _fmpq_charpoly(p.K, p.M)
        assert charpoly(p, column, 32) == _fmpq_charpoly(p.K, p.M, column, 32)


def flint_bordered(K, column, k):
    import flint

    K = flint.fmpz_mat(K)
    for i, v in enumerate(column):
        K[i, k] += v
    return K


@given(s=structures(max_n=5), data=st.data())
@examples(30)
def test_modular_pencil_determinant_with_small_primes(s, data):
    # small primes: many are needed (the CRT over a long run), those dividing det M are skipped, and a list too
    # short is a named error, never a wrong polynomial
    from sympy import sieve

    from antires_sym.zeros.charpoly import pencil_det

    p = zeros._Pencil(s, method="charpoly")
    primes = list(sieve.primerange(data.draw(st.integers(2, 60)), 10 ** 6))
    assert pencil_det(p.K, p.M, primes) == _fmpq_charpoly(p.K, p.M)
    with pytest.raises(InputError, match="ran out"):
        pencil_det(p.K, p.M, [2])


def test_modular_pencil_determinant_skips_primes_dividing_det_M():
    # m1 = 2, m2 = 1 (det M = 2): the prime 2 is skipped, 3, 5, 7, ... give det(K - lambda M) exactly
    import flint

    from antires_sym.zeros.charpoly import pencil_det

    K, M = flint.fmpz_mat([[1400, -400], [-400, 400]]), flint.fmpz_mat([[2, 0], [0, 1]])
    assert pencil_det(K, M, [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47]) == \
        flint.fmpq_poly([400000, -2200, 2])
    with pytest.raises(InputError, match="ran out"):
        pencil_det(K, M, [2] * 40)  # nothing but a prime dividing det M


def _scipy_ordering(rows):
    """The ordering as the exact engines took it before, with SciPy's reverse_cuthill_mckee."""
    import scipy.sparse
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    from antires_sym.engines import banded

    N = len(rows)
    natural = banded._bands(rows)
    if N < 3 or max(natural) <= 3:
        return None, natural
    r = [i for i, row in enumerate(rows) for _ in row]
    c = [j for row in rows for j in row]
    P = scipy.sparse.coo_matrix(([1.0] * len(r), (r, c)), shape=(N, N)).tocsr()
    perm = reverse_cuthill_mckee(P + P.T, symmetric_mode=True)
    bands = banded._bands(rows, perm)
    return ([int(p) for p in perm], bands) if max(bands) < max(natural) else (None, natural)


@given(data=st.data())
@examples(60)
def test_pencil_ordering_is_scipys_reverse_cuthill_mckee(data):
    # the pencil's SciPy-free reordering gives SciPy's permutation (reverse_cuthill_mckee on the pattern of
    # Z + Z^T) and the same bandwidths: random patterns, disconnected ones and ties in degree included
    from antires_sym.engines.banded import _ordering, _reverse_cuthill_mckee

    N = data.draw(st.integers(1, 40))
    rows = [dict.fromkeys(data.draw(st.sets(st.integers(0, N - 1), max_size=6)), 1) for _ in range(N)]
    if data.draw(st.booleans()):
        for i in range(N):
            rows[i][i] = 1
    import scipy.sparse
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    r = [i for i, row in enumerate(rows) for _ in row]
    c = [j for row in rows for j in row]
    P = scipy.sparse.coo_matrix(([1.0] * len(r), (r, c)), shape=(N, N)).tocsr()
    assert _reverse_cuthill_mckee(rows) == [int(x) for x in reverse_cuthill_mckee(P + P.T, symmetric_mode=True)]
    assert _ordering(rows) == _scipy_ordering(rows)


def test_pencil_ordering_of_the_models(heli):
    # the helicopter (wide natural band: reordered), a beam chain (band 3: kept) and the coupled helicopter
    from antires_sym.engines.banded import _ordering

    for s in (heli, beam_chain(30), assemble_coupled(heli, [(absorber(33, 3600, 1), 1)])):
        p = zeros._Pencil(s)
        rows = [dict.fromkeys({j for A in p.rows for j, v in A[i].items() if v}, 1) for i in range(s.N)]
        assert _ordering(rows) == _scipy_ordering(rows) and p.order == _scipy_ordering(rows)[0]



def test_exact_zeros_of_the_helicopter_import_no_scipy():
    # the pencil's ordering was SciPy's reverse_cuthill_mckee: its import was a quarter of the exact FRF markers of
    # `paper --plots`; now a response of the helicopter (charpoly route) loads no SciPy
    import subprocess
    import sys

    code = ("import sys; from antires_sym import zeros; from antires_sym.models import helicopter; "
            "x = zeros.response(helicopter(), 31); x.spectrum(dps=15); "
            "print(x.pencil.method, 'scipy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["charpoly", "False"]


# -- the FRF markers come from the exact roots ---------------------------------------------------------

def marker_xs(ax, label):
    return [float(x) for ln in ax.lines if ln.get_label() == label for x in ln.get_xdata()]


def test_plot_marks_a_zero_next_to_a_resonance():
    # load on mass 1 (k1 = 100 to ground), a light mass m2 = 1/100 on k2 = 1/100: x_1 = 0 at w = 1 exactly,
    # and a resonance at w = 0.99995, 5e-5 away: inside one step of any plotting grid (a sign-change search
    # skips the interval that holds a resonance, and loses the zero with it)
    from antires_sym import plots

    s = chain(["100", "1/100"], ["1", "1/100"])
    ax = plots.frequency_response([("light absorber", s)], 1, lo=0.5, hi=2, samples=300, w=None)
    assert marker_xs(ax, "light absorber: antiresonance") == [1.0]
    (res,) = marker_xs(ax, "light absorber: resonance")
    assert 0 < 1 - res < 1e-4
    with mpmath.workdps(30):  # the marker is the certified root of (1 - lambda)(100.01 - lambda) = 1/100
        lam = (mpmath.mpf("101.01") - mpmath.sqrt(mpmath.mpf("101.01") ** 2 - 400)) / 2
        assert abs(res - float(mpmath.sqrt(lam))) < 1e-14


def test_plot_marks_cancelled_pairs(heli):
    from antires_sym import plots

    ax = plots.frequency_response([("helicopter", heli)], 31, lo=10, hi=100, w=None)
    assert marker_xs(ax, "helicopter: cancelled") == pytest.approx([30.0, 40.8096409723, 73.9630578676], rel=1e-10)
    assert marker_xs(ax, "helicopter: antiresonance") == pytest.approx(
        [23.6714328703, 52.0302869148, 77.8856609724, 96.5949122664], rel=1e-10)
    # the float-only markers (exact=False) find the same zeros to float accuracy, and call the cancelled ones so
    fl = plots.frequency_response([("helicopter", heli)], 31, lo=10, hi=100, w=None, exact=False)
    assert marker_xs(fl, "helicopter: antiresonance") == pytest.approx(marker_xs(ax, "helicopter: antiresonance"),
                                                                        rel=1e-8)
    assert marker_xs(fl, "helicopter: cancelled") == pytest.approx(marker_xs(ax, "helicopter: cancelled"), rel=1e-8)


def test_a_banded_pencil_is_never_made_dense(monkeypatch):
    # the pencil took K and M as N x N lists, fmpz_mat and the rank of M before its estimate: an 8000-DOF
    # chain under --max-seconds 5 ran for minutes (3.6 GB at 300 s) instead of being refused at once
    import flint

    import antires_sym.zeros.pencil as zp
    from antires_sym import work
    from antires_sym.errors import WorkLimitError

    def refuse(*a, **k):
        raise AssertionError("a dense matrix of a banded pencil")

    to_list = DomainMatrix.to_list
    s = beam_chain(2000)
    monkeypatch.setattr(DomainMatrix, "to_list", lambda A: to_list(A) if A.shape[1] == 1 else refuse())
    monkeypatch.setattr(zp, "_dense", refuse)
    p = zeros._Pencil(s)
    assert p.method == "banded" and p.degree == s.N and p._ints == {}
    with work.limits(max_seconds=5), pytest.raises(WorkLimitError, match="above the limit of 5 s"):
        zeros.response(s, s.N - 1)
    monkeypatch.undo()
    small = zeros._Pencil(beam_chain(30))  # the same exact polynomials from the sparse rows as from dense ones
    assert small.K == flint.fmpz_mat([[small.rows[0][i].get(j, 0) for j in range(60)] for i in range(60)])
    assert zeros.response(beam_chain(30), 59).numerator == zeros.response(beam_chain(30), 59, method="dense").numerator
