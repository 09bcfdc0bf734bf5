"""Natural frequencies as targets: resonance assignment, avoidance bands, Sturm counts.

Textbook checks by hand (2-DOF and 3-DOF spring-mass chains, unit springs and masses, compared with
``==``), the helicopter's mixed antiresonance + resonance system, and a float cross-check of every
resonance solution by an independent generalized eigensolver (scipy's QZ on the modified pencil).
"""

from fractions import Fraction

import flint
import numpy as np
import pytest
from structures import chain
from sympy import QQ

from antires_sym.errors import InputError, ResonanceError
from antires_sym.methods.appendant import point_mass
from antires_sym.multi import solve
from antires_sym.sturm import count_below, count_in, inertia, inertia_arb


def _rational(cls, i):
    """Coordinate i of a class of degree 1 as a Fraction (theta = -q(0))."""
    assert cls.degree == 1
    th = -cls.q(0)
    n, d = cls.coords[i]
    v = n(th) / d(th)
    return Fraction(int(v.p), int(v.q))


def _eigs(K, M):
    """Finite real eigenvalues of K - lambda M, ascending (scipy's QZ: shares nothing with the engine)."""
    from scipy.linalg import eig

    lam = eig(K, M, right=False)
    lam = lam[np.isfinite(lam)]
    assert np.all(np.abs(lam.imag) <= 1e-8 * np.maximum(1, np.abs(lam.real)))
    return np.sort(lam.real)


def _check_float(r, structure):
    """Every real solution: each resonance target W^2 an eigenvalue of the modified pencil (QZ); every realizable
    design: W^2 an eigenvalue (relative 1e-9), its mode j = 1 + the eigenvalues below, the band counts equal."""
    from scipy.linalg import eig

    from antires_sym.spillover import Guard

    pencil = Guard(structure).pencil([g.change for g in r.groups])
    checked = 0
    for sol in r.solutions:
        K, M = pencil.float_matrices([float(b.mid()) for b in sol.balls])
        for res in r.resonances:  # every real solution, whatever its class: det(K - W^2 M) = 0 there
            L = float(res.w) ** 2
            lam = eig(K, M, right=False)  # QZ: complex eigenvalues where the pencil is not definite
            lam = lam[np.isfinite(lam)]
            # relative 1e-7: a non-realizable design (alpha < -1, a negative mass or stiffness) can make the
            # pencil indefinite and the eigenvalue ill-conditioned, far above the 1e-9 of a definite pencil
            assert np.min(np.abs(lam - L)) <= 1e-7 * L, (sol.cls, sol.values, res.w)
        if not sol.realizable:
            continue
        lam = _eigs(K, M)
        for w, j in sol.modes:
            L = float(w) ** 2
            # the eigensolver's backward error is ~u ||K|| / ||M||-relative; 1e-9 is far above it for these
            # pencils (the helicopter's eigenvalues near 60 rad/s come out of QZ to ~1e-12 relatively)
            near = np.abs(lam - L) <= 1e-9 * L
            assert near.sum() == 1, (sol.values, w, lam[np.argsort(np.abs(lam - L))[:3]])
            assert int(np.sum(lam < L * (1 - 1e-9))) == j - 1
            checked += 1
        for lo, hi, n in sol.in_bands:
            inside = np.sum((lam >= float(lo) ** 2 * (1 - 1e-9)) & (lam <= float(hi) ** 2 * (1 + 1e-9)))
            assert inside == n
    return checked


# -- the Sturm counts -------------------------------------------------------------------------------

def test_inertia_exact_blocks_and_zero_pivots():
    q = flint.fmpq
    assert inertia([[q(0), q(1)], [q(1), q(0)]]) == (1, 0, 1)  # every diagonal zero: a 2 x 2 block
    assert inertia([[0, 0, 1], [0, 0, 0], [1, 0, 0]]) == (1, 1, 1)
    assert inertia([[1, 2], [2, 4]]) == (0, 1, 1)
    A = [[q(2), q(-1), q(0)], [q(-1), q(2), q(-1)], [q(0), q(-1), q(2)]]  # eigenvalues 2, 2 -+ sqrt 2
    assert inertia([[a - (2 if i == j else 0) for j, a in enumerate(row)] for i, row in enumerate(A)]) == (1, 1, 1)


def test_inertia_arb_undecided_and_singular():
    A = flint.arb_mat([[1, 2], [2, 4]])
    assert inertia_arb(A) is None  # singular: a pivot ball contains 0
    assert inertia_arb(A, 1) == (0, 1, 1)
    assert inertia_arb(flint.arb_mat([[0, 0], [0, 0]]), 1) is None  # nullity 2 is not 1


def test_counts_against_the_helicopters_natural_frequencies():
    from antires_sym.methods.appendant import natural_frequencies
    from antires_sym.models import helicopter

    s = helicopter()
    nf = natural_frequencies(s, dps=10)
    for w in (10, 26, 31, 60, 70, 130):
        expect = sum(f.multiplicity for f in nf if f.omega < w)
        assert count_below(s.K, s.M, w * w) == expect
    assert count_in(s.K, s.M, 54 ** 2, 66 ** 2) == 0  # 40.8 and 73.96 rad/s on either side
    assert count_in(s.K, s.M, 30 ** 2, 30 ** 2) == 1  # the 30 rad/s mode exactly at the edges


# -- textbook systems, by hand --------------------------------------------------------------------------

def test_two_dof_mass_for_a_natural_frequency_closed_form():
    """k1 = k2 = k, m2 = m: det(K - W^2 M) = (2k - W^2 m1)(k - W^2 m) - k^2 = 0 gives
    m1 = (2k - k^2 / (k - W^2 m)) / W^2; k = m = 1, W = 1/2: m1 = 8/3, an added 5/3, the first mode
    (the pencil's eigenvalues are then lambda = 1/4 and 3/2: 8 lambda^2 - 14 lambda + 3 = 0)."""
    s = chain([1, 1], [1, 1], load=[0, 1])
    r = solve(s, [point_mass(1, 1)], resonances=["1/2"], dps=20)
    assert r.system == "square" and r.complex_solutions == 1
    k, m, W = Fraction(1), Fraction(1), Fraction(1, 2)
    m1 = (2 * k - k * k / (k - W * W * m)) / (W * W)
    assert _rational(r.elimination.classes[0], 0) == m1 - 1 == Fraction(5, 3)
    (sol,) = r.solutions
    assert sol.realizable and sol.modes == ((QQ(1, 2), 1),)
    assert _check_float(r, s) == 1
    # W = 1: k - W^2 m = 0, the formula's pole; det(K - M) = -k^2 whatever m1: no design
    r1 = solve(s, [point_mass(1, 1)], resonances=[1], dps=20)
    assert r1.complex_solutions == 0 and r1.solutions == ()
    assert any("no design puts a natural frequency there" in n for n in r1.notes)


def test_two_dof_avoidance_bands_counted_exactly():
    s = chain([1, 1], [1, 1], load=[0, 1])
    r = solve(s, [point_mass(1, 1)], resonances=["1/2"], avoid=["1:1.2", "1.2:1.3", "0.5:0.6"], dps=20)
    (sol,) = r.solutions
    # natural frequencies w = 1/2 and sqrt(3/2) = 1.2247...: none in [1, 1.2], one in [1.2, 1.3], and the
    # assigned 1/2 exactly at the edge of [0.5, 0.6] (decided on the class: Delta at 1/2 vanishes)
    assert [n for _, _, n in sol.in_bands] == [0, 1, 1]
    assert sol.rejected and "in 6/5..13/10 rad/s" in sol.reject_reason
    assert r.designs == ()
    assert _check_float(r, s) == 1


def test_three_dof_antiresonance_and_resonance_mixed_closed_form():
    """Chain of three unit springs (fixed-free) and unit masses, load on DOF 3; beta1 on DOF 1, beta2 on DOF 3.

    x_3 = 0 at w_a: the structure with DOF 3 held resonates, det [[2 - l m1, -1], [-1, 2 - l]] = 0 at
    l = w_a^2 = 1/4: m1 = (2 - 1/(2 - l)) / l = 40/7, beta1 = 33/7.  Then det(K - W^2 M) is affine in
    m3: at W = 3/2 (l = 9/4), expanding along the last row, m3 = 88/27, beta2 = 61/27; W is the third
    (highest) natural frequency.
    """
    s = chain([1, 1, 1], [1, 1, 1], load=[0, 0, 1])
    r = solve(s, [point_mass(1, 1), point_mass(3, 1)], ["3@1/2"], resonances=["3/2"], dps=20)
    assert r.system == "square" and r.complex_solutions == 1
    la, L = Fraction(1, 4), Fraction(9, 4)
    m1 = (2 - 1 / (2 - la)) / la
    # det(K - L M) = (1 - L m3) d2 - (2 - L m1), d2 = (2 - L m1)(2 - L) - 1
    d2 = (2 - L * m1) * (2 - L) - 1
    m3 = (d2 - (2 - L * m1)) / (L * d2)
    cls = r.elimination.classes[0]
    assert (_rational(cls, 0), _rational(cls, 1)) == (m1 - 1, m3 - 1) == (Fraction(33, 7), Fraction(61, 27))
    (sol,) = r.solutions
    assert sol.realizable and sol.modes == ((QQ(3, 2), 3),)
    assert _check_float(r, s) == 1


def test_three_dof_two_natural_frequencies_and_an_overdetermined_triple():
    s = chain([1, 1, 1], [1, 1, 1], load=[0, 0, 1])
    g = [point_mass(1, 1), point_mass(3, 1)]
    r = solve(s, g, resonances=["1/4", "3/2"], dps=20)
    assert r.system == "square" and r.complex_solutions >= 1
    assert _check_float(r, s) >= 1
    for sol in r.designs:
        assert [j for _, j in sol.modes] in ([1, 2], [1, 3])
    # over-determined: a third natural frequency among three DOF cannot be placed too (decided exactly)
    over = solve(s, g, resonances=["1/4", "3/2", "1"], dps=20)
    assert over.system == "over" and over.common is False


def test_resonance_targets_refused_where_they_mean_nothing():
    s = chain([1, 1], [1, 1], load=[0, 1])
    with pytest.raises(InputError, match="also an antiresonance target"):
        solve(s, [point_mass(1, 1)], ["1@1/2"], resonances=["1/2"])
    with pytest.raises(InputError, match="given twice"):
        solve(s, [point_mass(1, 1)], resonances=[1, "1"])
    with pytest.raises(InputError, match="LO:HI"):
        solve(s, [point_mass(1, 1)], resonances=["1/2"], avoid=["3"])
    with pytest.raises(InputError, match="0 <= LO <= HI"):
        solve(s, [point_mass(1, 1)], resonances=["1/2"], avoid=["3:2"])
    with pytest.raises(ResonanceError, match="resonance target w = 1 rad/s: the host itself resonates"):
        solve(chain([1], [1], load=[1]), [point_mass(1, 1)], resonances=[1])


def _powmod(b, k, q):
    out = flint.fmpq_poly([1])
    while k:
        if k & 1:
            out = (out * b) % q
        b, k = (b * b) % q, k >> 1
    return out


def test_a_coordinate_known_up_to_a_huge_factor_is_enclosed_through_its_canonical_form(monkeypatch):
    """Two resonance targets on the helicopter (50 and 100 rad/s; stiffness of 12, 19 + mass of 14, 17: 64
    solutions in four classes of degree 16) ended in PrecisionError after minutes: the fraction-free gcd over
    K = QQ(theta) gives the second coordinate as n/d known up to a factor u in K, and there n and d had
    1.5-4 Mbit coefficients against q's 1-2.6 kbit.  u's conjugates differ enormously in size, so n(theta_i)
    cancels about a million digits at some roots.  The same, small: the 3-DOF chain's class of degree 2 with
    n, d multiplied by u = (3 - t)^25000 mod q (u(theta_1) ~ 1e-16000, u(theta_2) ~ 1e+20000).  Without
    :mod:`antires_sym.multi.reduce` the solve fails; with it the class is put in its canonical form
    c(theta) = n d^-1 mod q (found by primes, proven exactly) and every solution comes out as before."""
    import importlib

    from antires_sym.errors import PrecisionError
    from antires_sym.multi import elimination as elim
    from antires_sym.multi.reduce import canonical, is_large, reduced

    S = importlib.import_module("antires_sym.multi.solve")
    s = chain([1, 1, 1], [1, 1, 1], load=[0, 0, 1])
    g = [point_mass(1, 1), point_mass(3, 1)]
    plain = solve(s, g, resonances=["1/4", "3/2"], dps=20)
    eliminate = elim.eliminate

    def blown_up(*args, **kwargs):
        el = eliminate(*args, **kwargs)
        out = []
        for c in el.classes:
            u = _powmod(flint.fmpq_poly([3, -1]), 25000, c.q)
            (n, d) = c.coords[1]
            out.append(elim.SolutionClass(c.q, (c.coords[0], ((n * u) % c.q, (d * u) % c.q)), c.verified))
        return elim.Elimination(tuple(out), el.form, el.eliminant, el.removed)

    (c,) = blown_up(list(plain.equations), plain.equations[0].context()).classes
    n, d = c.coords[1]
    assert is_large(n, d, c.q) and n.numer().height_bits() > 200000
    n0, d0 = plain.elimination.classes[0].coords[1]
    assert canonical(n, d, c.q) == canonical(n0, d0, c.q) == reduced(c).coords[1][0]  # exact, ==
    assert reduced(plain.elimination.classes[0]) is plain.elimination.classes[0]  # small coordinates: kept

    monkeypatch.setattr(S.elim, "eliminate", blown_up)
    r = solve(s, g, resonances=["1/4", "3/2"], dps=20)
    assert [x.texts for x in r.solutions] == [x.texts for x in plain.solutions] and len(r.solutions) == 2
    assert all(x.certified for x in r.solutions)
    assert [x.modes for x in r.designs] == [x.modes for x in plain.designs]
    assert _check_float(r, s) == _check_float(plain, s) >= 1
    monkeypatch.setattr(S, "reduced", lambda cls: cls)  # the fault: the fraction evaluated as it is
    with pytest.raises(PrecisionError, match="lose more than 4000 digits"):
        solve(s, g, resonances=["1/4", "3/2"], dps=20)


# -- the helicopter ---------------------------------------------------------------------------------------

def test_helicopter_mixed_antiresonance_and_resonance():
    """Stiffness of 12, 19 and mass of 14, 17: DOF 31 antiresonant at 60 rad/s and a natural frequency at 50."""
    from antires_sym.methods.modification import Modification
    from antires_sym.models import helicopter

    s = helicopter()
    r = solve(s, [Modification((12, 19)), Modification((14, 17), "mass")], ["31@60"], resonances=[50], dps=12)
    assert r.system == "square" and r.complex_solutions == 28 == r.bound
    real = [x for x in r.solutions if x.realizable]
    assert len(real) == 11 and all(x.certified for x in real)
    assert sorted(j for x in real for _, j in x.modes) == [8, 8, 9, 9, 10, 10, 10, 11, 11, 12, 12]
    assert _check_float(r, s) == 11
    d = r.to_dict()
    assert d["resonances"][0]["text"] == "50" and d["solutions"][0]["modes"][0]["w"]["text"] == "50"


def test_helicopter_least_mass_away_from_the_blade_passage_band():
    """DOF 31 antiresonant at 60 rad/s, least added mass, no natural frequency in 54-66 rad/s (+-10 %)."""
    from antires_sym.methods.modification import Modification
    from antires_sym.models import helicopter

    s = helicopter()
    r = solve(s, [Modification((14, 17), "mass"), point_mass(27, 1)], ["31@60"], cost="mass", avoid=["54:66"],
              dps=12)
    best = r.least_cost
    assert best is not None and best.in_bands == ((54, 66, 0),)
    assert best.values == ("-0.554091832061", "80.6600536821")
    # every other realizable critical point has a natural frequency in the band, counted exactly
    others = [x for x in r.solutions if x.realizable and x is not best]
    assert others and all(x.rejected and x.in_bands[0][2] >= 1 for x in others)
    _check_float(r, s)


def test_search_avoidance_column_and_filter():
    """``search(avoid=...)``: every realizable row counts its natural frequencies in the band; ranked() drops
    the ones with any.  The single-element stiffness design of 12 for 31 @ 60 rad/s has its nearest natural
    frequency at 65.09 rad/s (README, spill-over guard): inside 54-66."""
    from antires_sym.models import helicopter
    from antires_sym.search import candidates, search
    from antires_sym.spillover import Guard

    s = helicopter()
    cands = candidates(s, elements=[12, 19], properties=("stiffness",))
    res = search(s, cands, [31], [60], margins="none", avoid=["54:66"], workers=0)
    good = [r for r in res.rows if r.cls == "antiresonance"]
    assert good and all(r.in_band in ("0", "1", "2") for r in good)
    assert any(r.in_band != "0" for r in good)
    ranked = res.ranked("change")
    assert ranked and all(r.in_band == "0" for r in ranked)
    for r in good:  # the float cross-check, at the printed alpha
        c = next(c for c in cands if c.index == r.candidate)
        K, M = Guard(s).pencil([c.design(s)]).float_matrices([float(r.value)])
        lam = _eigs(K, M)
        assert int(np.sum((lam >= 54.0 ** 2) & (lam <= 66.0 ** 2))) == int(r.in_band)
    assert "in_band" in res.to_csv().splitlines()[0]


def test_sweep_avoidance_counts_match_the_eigensolver():
    from antires_sym.methods.modification import Modification
    from antires_sym.models import helicopter
    from antires_sym.spillover import Guard
    from antires_sym.sweep import sweep

    s = helicopter()
    mod = Modification((12, 19))
    (L,) = sweep(s, mod, 31, [55, 60, 65], dps=10, avoid=["54:66"])
    assert L.bands == ((54, 66),) and len(L.in_band) == 3
    pencil = Guard(s).pencil([mod])
    seen = set()
    for p, counts in zip(L.points, L.in_band):
        assert len(counts) == len(p.realizable)
        for cr, n in zip(p.realizable, counts):
            K, M = pencil.float_matrices([float(cr.root.value)])
            lam = _eigs(K, M)
            assert n == int(np.sum((lam >= 54.0 ** 2) & (lam <= 66.0 ** 2)))
            seen.add(n)
    assert seen == {0, 1}  # both sides of the band's edge are met along the sweep
    assert "[1]" in L.table() and [[x["text"] for x in b] for b in L.to_dict()["avoid"]] == [["54", "66"]]


def test_least_cost_with_a_band_is_approached_on_the_band_edge():
    """2-DOF chain, load on DOF 1: x_1 = 0 at w = 1/2 needs m2 = k2 / w^2 = 4 (beta2 = 3, whatever m1).  The
    least-cost critical point alpha1 = 0 has w_1 = 0.342 rad/s, inside the band [0.3, 0.4]; for every
    m1 > 0 below 175/36 the first mode stays in (0.3, 0.354), and m1 = (2 - 1/(1 - 4 l)) / l at l = 0.09
    puts it on the edge w = 0.3: alpha1 = 175/36 - 1 = 139/36, the infimum (not attained)."""
    from antires_sym.methods.modification import Modification

    s = chain([1, 1], [1, 1], load=[1, 0])
    r = solve(s, [Modification((100,), "mass"), point_mass(2, 1)], ["1@1/2"], avoid=["0.3:0.4"], dps=15)
    assert r.system == "under" and r.least_cost is None
    (crit,) = [x for x in r.solutions if x.realizable]
    assert crit.values == ("0", "3.00000000000000") and crit.in_bands == ((QQ(3, 10), QQ(2, 5), 1),)
    x = r.infimum
    lam = Fraction(9, 100)
    m1 = (2 - 1 / (1 - 4 * lam)) / lam
    assert m1 - 1 == Fraction(139, 36)
    with flint.ctx.workprec(200):  # 139/36 as a ball of radius 2^-200
        assert x.balls[0].contains(flint.arb(flint.fmpq(139, 36))) and x.balls[1].contains(3)
    assert x.radius < 1e-14
    assert x.in_bands == ((QQ(3, 10), QQ(2, 5), 1),)  # the one on the edge
    assert "approached at a band edge" in r.notes[-1]
    assert r.to_dict()["infimum"]["values"][1]["text"] == "3.00000000000000"


# -- the command line ---------------------------------------------------------------------------------------

def _cli(capsys, *argv):
    from antires_sym.cli import main

    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_cli_solve_resonance_and_avoid(capsys):
    import json

    argv = ["solve", "--group", "12,19", "--group", "14,17:mass", "--target", "31@60", "--resonance", "50",
            "--avoid", "54:66", "--dps", "10"]
    status, out, _ = _cli(capsys, *argv)
    assert status == 0
    assert "a natural frequency at w = 50 rad/s" in out and "avoid: 54..66 rad/s" in out
    assert "the 12th natural frequency at w = 50 rad/s" in out and "rejected: 1 natural frequency in 54..66" in out
    status, out, _ = _cli(capsys, *argv, "--json")
    d = json.loads(out)
    def texts(xs):  # --json numbers are {"value", "text", "exact"?} objects
        return [x["text"] if isinstance(x, dict) else texts(x) for x in xs]

    assert status == 0 and texts(d["resonances"]) == ["50"] and texts(d["avoid"]) == [["54", "66"]]
    real = [x for x in d["solutions"] if x["realizable"]]
    assert len(real) == 11 and all(len(x["modes"]) == 1 and texts(x["in_bands"][0]["band"]) == ["54", "66"]
                                   for x in real)
    assert any(x["rejected"] and x["in_bands"][0]["count"] == 1 for x in real)


def test_cli_resonance_only_and_bad_bands(capsys):
    status, out, err = _cli(capsys, "solve", "--group", "12,19", "--resonance", "50", "--avoid", "66:54")
    assert status == 2 and "0 <= LO <= HI" in err
    status, out, err = _cli(capsys, "solve", "--group", "12,19", "--resonance", "abc")
    assert status == 2 and "--resonance 'abc'" in err
    status, out, _ = _cli(capsys, "solve", "--group", "12,19", "--resonance", "50", "--dps", "10")
    assert status == 0 and "natural frequency at w = 50 rad/s" in out


def test_cli_search_and_sweep_avoid(capsys):
    status, out, _ = _cli(capsys, "search", "--dof", "31", "--omega", "60", "--property", "stiffness",
                          "--elements-from", "12-13", "--margins", "none", "--avoid", "54:66", "--workers", "0")
    assert status == 0 and "no natural frequency in 54..66 rad/s" in out
    status, out, _ = _cli(capsys, "sweep", "--elements", "12", "19", "--dof", "31", "--omega-range", "55", "65",
                          "--points", "3", "--avoid", "54:66", "--dps", "8")
    assert status == 0 and "[1]" in out and "[0]" in out


# -- the pole-zero map ---------------------------------------------------------------------------------------

def test_pole_zero_map_crossings_and_free_intervals_on_the_helicopter():
    import mpmath

    from antires_sym.methods.modification import Modification
    from antires_sym.models import helicopter
    from antires_sym.multi.poles import pole_zero_map
    from antires_sym.spillover import Guard

    s = helicopter()
    mod = Modification((12, 19))
    pz = pole_zero_map(s, mod, 31, ("-0.99", 1), w_max=130, points=9, avoid=["54:66"])
    pencil = Guard(s).pencil([mod])
    assert [mpmath.nstr(c.w, 6) for c in pz.crossings] == ["74.0661", "110.964", "127.872", "74.2533"]
    for c in pz.crossings:  # a natural frequency of the modified structure, by QZ
        lam = _eigs(*pencil.float_matrices([float(c.p)]))
        assert np.min(np.abs(lam - float(c.w) ** 2)) <= 1e-8 * float(c.w) ** 2
    (free,) = pz.free
    ends = [float(v) for f in free for v in f.bounds]
    assert [round(v, 6) for v in ends] == [-0.99, -0.989962, -0.982767, -0.929974, -0.740418, 1.0]
    for v in ends[1:-1]:  # at an interior end a natural frequency sits on a band edge (54 or 66)
        w = np.sqrt(_eigs(*pencil.float_matrices([v])).clip(0))
        assert min(abs(w - 54).min(), abs(w - 66).min()) < 1e-4
    for (a, b) in zip(ends[::2], ends[1::2]):  # free inside, by QZ
        w = np.sqrt(_eigs(*pencil.float_matrices([(a + b) / 2])).clip(0))
        assert not np.any((w >= 54) & (w <= 66))
    ax = pz.plot()
    assert ax.figure is not None and "DOF 31" in ax.get_title()
    from antires_sym.plots import root_locus  # re-exported from plots.poles

    assert root_locus(pz, title="t").get_title() == "t"


def test_cli_sweep_poles(capsys):
    status, out, _ = _cli(capsys, "sweep", "--elements", "12", "19", "--dof", "31", "--omega-range", "1", "130",
                          "--poles", "-0.99:1", "--avoid", "54:66", "--points", "5")
    assert status == 0 and "alpha1 = -0.2785288356, w = 74.25329549 rad/s" in out
    assert "-0.74041783 .. 1.0" in out


def test_cli_solve_locus_with_avoid(capsys, tmp_path):
    import json

    png = tmp_path / "locus.png"
    status, out, _ = _cli(capsys, "solve", "--group", "12,19", "--target", "31", "--locus", "40:80", "--avoid", "54:66",
                          "--plot", str(png))
    assert status == 0 and png.stat().st_size > 0
    assert "band 54..66 rad/s free of natural frequencies for alpha1 in: -0.99266716 .. -0.98996239" in out
    status, out, _ = _cli(capsys, "solve", "--group", "12,19", "--target", "31", "--locus", "40:80", "--avoid", "54:66",
                          "--json")
    (band,) = json.loads(out)["locus"]["avoid"]
    assert [b["text"] for b in band["band"]] == ["54", "66"] and band["free"][-1]["from"]["text"] == "-0.740417830665"


def test_one_frequency_alone_is_one_resonance_target_and_one_band_text_one_band():
    """``resonances="75"`` was the targets 7 and 5, silently; ``resonances=75`` a TypeError; ``avoid="54:66"``
    the bands '5', '4', ... ("write LO:HI" about '5'); ``"31@"`` the target 31 at the default frequency."""
    from antires_sym.multi.targets import ResonanceTarget, as_bands, as_resonances, as_targets, parse_target

    assert as_resonances("75") == as_resonances(75) == as_resonances(["75"]) == (ResonanceTarget(75),)
    assert as_resonances(ResonanceTarget(75)) == (ResonanceTarget(75),)
    with pytest.raises(InputError, match="resonances must be a sequence"):
        as_resonances(None)
    assert as_bands("54:66") == as_bands(["54:66"]) == ((54, 66),)
    with pytest.raises(InputError, match="avoid must be a sequence"):
        as_bands(54)
    for bad in ("31@", "31@ "):
        with pytest.raises(InputError, match="no frequency after '@'"):
            parse_target(bad, 60)
        with pytest.raises(InputError, match="no frequency after '@'"):
            as_targets([bad], 60)
    assert parse_target("31", 60).w == 60
