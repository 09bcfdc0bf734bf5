"""Certified roots: enclosures, multiplicities, clusters, extreme sizes, exact comparisons.

Every enclosure claim is checked against an independent recomputation: the
same polynomial isolated at twice the precision (its balls must lie inside the
first ones) or a closed form evaluated by mpmath at many more digits.
"""

from fractions import Fraction

import flint
import mpmath
import pytest
from sympy import QQ

from antires_sym.errors import InvalidValueError, PrecisionError
from antires_sym.roots import compare, isolate, near, refine, to_flint


def _poly(*factors):
    """Product of ascending coefficient lists, as flint.fmpq_poly."""
    p = flint.fmpq_poly([1])
    for f in factors:
        p *= to_flint(f)
    return p


def _contains(outer, inner):
    """Every root of ``inner`` (a list) lies in exactly one enclosure of ``outer``."""
    for r in inner:
        hits = [o for o in outer if o.enclosure.contains(r.enclosure)]
        assert len(hits) == 1, (r.text, [o.text for o in outer])
        assert hits[0].multiplicity == r.multiplicity


def _rel_radius_ok(r, dps):
    # the requested precision: the Arb ball's relative radius is below 10^-dps
    ball = r.enclosure
    if r.exact == 0:
        return ball.is_zero() and ball.is_exact()
    return (ball.real.rad() + ball.imag.rad()) < ball.abs_lower() * flint.arb(10) ** (-dps)


EPS = Fraction(1, 10**40)
QEPS = QQ(1, 10**40)


@pytest.mark.parametrize("dps", [1, 5, 30, 200])
def test_clustered_rational_roots_are_exact_and_ordered(dps):
    rs = isolate(_poly([-1, 1], [-1 - EPS, 1]), dps)
    assert [r.exact for r in rs] == [1, 1 + QEPS]
    assert all(r.multiplicity == 1 and r.is_real for r in rs)
    assert rs[0].interval == (1, 1) and rs[1].interval == (1 + QEPS, 1 + QEPS)


@pytest.mark.parametrize("dps", [1, 3, 30, 200])
def test_clustered_irrational_roots_are_separated_exactly(dps):
    # (x^2 - 2)(x^2 - 2 - 1e-40): four real roots, two pairs 3.5e-41 apart
    rs = isolate(_poly([-2, 0, 1], [-2 - EPS, 0, 1]), dps)
    assert len(rs) == 4 and all(r.is_real and r.exact is None for r in rs)
    assert [r.factor == to_flint([-2, 0, 1]) for r in rs] == [False, True, True, False], \
        "the sqrt(2) pair sits between the sqrt(2 + eps) pair"
    # order decided exactly: each consecutive pair separated by a rational
    for a, b in zip(rs, rs[1:]):
        lo, hi = a.interval, b.interval
        assert compare(a, b.interval[1]) < 0 and compare(b, a.interval[0]) > 0, (lo, hi)
    with mpmath.workdps(dps + 60):
        truth = [-mpmath.sqrt(2 + mpmath.mpf(10) ** -40), -mpmath.sqrt(2), mpmath.sqrt(2),
                 mpmath.sqrt(2 + mpmath.mpf(10) ** -40)]
        for r, t in zip(rs, truth):
            assert abs(r.value - t) <= r.radius
            assert _rel_radius_ok(r, dps)


def test_cluster_needs_the_digits_to_tell_them_apart():
    rs = isolate(_poly([-2, 0, 1], [-2 - EPS, 0, 1]), 50)
    assert rs[0].text != rs[1].text and rs[2].text != rs[3].text
    assert isolate(_poly([-2, 0, 1], [-2 - EPS, 0, 1]), 30)[2].text == \
        isolate(_poly([-2, 0, 1], [-2 - EPS, 0, 1]), 30)[3].text


@pytest.mark.parametrize("m", [2, 7, 25])
def test_high_multiplicity(m):
    p = _poly(*([[-2, 0, 1]] * m), *([[3, 1]] * (m + 1)), [0, 1])
    rs = isolate(p, 40)
    assert [(r.text[:10], r.multiplicity) for r in rs] == [
        ("-3.0000000", m + 1), ("-1.4142135", m), ("0", 1), ("1.41421356", m)]
    assert rs[0].exact == -3 and rs[2].exact == 0
    _contains(rs, isolate(p, 80))


def test_zero_root_is_exact_with_its_multiplicity():
    rs = isolate([0, 0, 0, 5, 1], 10)
    assert [(r.exact, r.multiplicity) for r in rs] == [(-5, 1), (0, 3)]
    assert rs[1].text == "0" and rs[1].radius == 0


@pytest.mark.parametrize("scale", [10**400, Fraction(1, 10**400)])
def test_huge_and_tiny_coefficients(scale):
    # x^2 - 2 scale^2: roots +-sqrt(2) * scale, far outside float range
    p = [-2 * scale * scale, 0, 1]
    rs = isolate(p, 25)
    with mpmath.workdps(60):
        s = mpmath.mpf(scale.numerator) / scale.denominator if isinstance(scale, Fraction) else mpmath.mpf(scale)
        for r, t in zip(rs, (-mpmath.sqrt(2) * s, mpmath.sqrt(2) * s)):
            assert abs(r.value - t) <= r.radius
            assert r.radius <= abs(t) * mpmath.mpf(10) ** -24  # 25 digits, rounding of the last included
    assert compare(rs[1], 0) == 1 and compare(rs[0], 0) == -1


def test_huge_coefficients_with_moderate_roots():
    # 10^300 (x - 1/3)(x^2 + x + 1): the scale must not matter
    p = _poly([-Fraction(1, 3), 1], [1, 1, 1]) * 10**300
    rs = isolate(p, 30)
    assert rs[0].exact == QQ(1, 3)
    assert not rs[1].is_real and not rs[2].is_real
    with mpmath.workdps(60):
        w = mpmath.mpc(-0.5, mpmath.sqrt(3) / 2)
        assert min(abs(r.value - w) for r in rs[1:]) <= max(r.radius for r in rs[1:])


@pytest.mark.parametrize("dps", [1, 2, 15, 60, 200])
def test_enclosures_contain_roots_at_twice_the_precision(dps):
    p = _poly([-7, 3, 0, 1], [5, 0, 0, 0, 0, -1, 1], [-Fraction(2, 3), 1], [1, 0, 1])
    rs = isolate(p, dps)
    assert all(_rel_radius_ok(r, dps) for r in rs)
    _contains(rs, isolate(p, 2 * dps))
    # the reported decimal value is within the reported radius of the root
    for r, r2 in zip(rs, isolate(p, 2 * dps)):
        with mpmath.workdps(3 * dps + 20):
            assert abs(r.value - r2.value) <= r.radius + r2.radius


def test_text_has_the_requested_digits_and_is_the_value():
    r = isolate([-2, 0, 1], dps=7)[1]
    assert r.text == "1.414214"
    with mpmath.workdps(40):
        assert abs(r.value - mpmath.mpf("1.414214")) < mpmath.mpf(10) ** -15
    assert isolate([-2, 0, 1], dps=1)[1].text == "1"


def test_real_roots_are_real_exactly_and_complex_come_in_pairs():
    rs = isolate([2, -2, 1], 20)  # 1 +- i
    assert [r.is_real for r in rs] == [False, False]
    assert rs[0].interval is None
    assert {r.text for r in rs} == {"1.0000000000000000000 + 1.0000000000000000000j",
                                    "1.0000000000000000000 - 1.0000000000000000000j"}
    with pytest.raises(InvalidValueError, match="real root"):
        compare(rs[0], 0)


def test_compare_is_exact_at_the_boundary():
    # a rational root exactly at the bound compares equal, an irrational never does
    assert compare(isolate([1, 1], 5)[0], -1) == 0
    r = isolate([-2, 0, 1], 3)[1]  # sqrt 2, enclosure much wider than the bound's distance
    assert compare(r, Fraction(14142135623730950488, 10**19)) == 1
    assert compare(r, Fraction(14142135623730950489, 10**19)) == -1


def test_refine_identifies_the_same_root():
    p = _poly([-2, 0, 1], [-2 - EPS, 0, 1])
    for r in isolate(p, 3):
        r2 = refine(r, 60)
        assert r.enclosure.contains(r2.enclosure) and r2.factor == r.factor
        assert _rel_radius_ok(r2, 60)


def test_near_decides_claimed_roots():
    ok, hits = near([-2, 0, 1], "-1.41421356", "1e-8")
    assert ok and hits[0].text.startswith("-1.41421356")
    assert not near([-2, 0, 1], "-1.41421356", "1e-9")[0]  # |sqrt2 - 1.41421356| = 2.4e-9
    assert near([1, 1], "-1.5", "0.5")[0]  # exactly on the edge: <= tol
    assert not near([1, 1], "-1.5", "0.4999")[0]
    assert near([2, -2, 1], ("1", "1.00011"), "1.2e-4")[0]  # root 1 + i
    assert not near([2, -2, 1], ("1", "1.00011"), "1e-4")[0]
    # a complex root exactly on the circle: balls never decide it, and we say so
    with pytest.raises(PrecisionError, match="within"):
        near([2, -2, 1], ("1.00003", "-0.99996"), "5e-5")  # distance exactly 5e-5


def test_bad_inputs_name_the_culprit():
    with pytest.raises(InvalidValueError, match="zero polynomial"):
        isolate([0, 0], 5)
    with pytest.raises(InvalidValueError, match="dps"):
        isolate([1, 1], 0)
    with pytest.raises(InvalidValueError, match="tolerance"):
        near([1, 1], 0, -1)
    assert isolate([3], 5) == []


def test_precision_cap_raises_precision_error(monkeypatch):
    import antires_sym.roots.isolation as isolation

    monkeypatch.setattr(isolation, "_MAX_BITS", 128)
    with pytest.raises(PrecisionError, match="could not isolate"):
        isolate([-2, 0, 1], 200)


@pytest.mark.parametrize("dps", [20, 60, 200])
def test_rational_roots_have_balls_at_the_requested_precision(dps):
    # 1/3 is not a binary fraction: its ball must still be 10^-dps tight (it was 53 bits once)
    rs = isolate([1, -3], dps)
    assert rs[0].exact == QQ(1, 3)
    assert _rel_radius_ok_ball(rs[0], dps)
    assert _rel_radius_ok_ball(refine(rs[0], 2 * dps), 2 * dps)


def _rel_radius_ok_ball(r, dps):
    ball = r.enclosure
    return (ball.real.rad() + ball.imag.rad()) < ball.abs_lower() * flint.arb(10) ** (-dps)


# -- exact decisions at the boundary (realizability, cancellation, identically zero) -------------

from sympy import Poly, Symbol  # noqa: E402

from antires_sym.response import RationalResponse  # noqa: E402


def _response(g_factors, delta_factors, param="alpha", lower=-1):
    x = Symbol(param)
    g = Poly(1, x, domain=QQ)
    for f in g_factors:
        g *= Poly(f, x, domain=QQ)
    D = Poly(1, x, domain=QQ)
    for f in delta_factors:
        D *= Poly(f, x, domain=QQ)
    return RationalResponse(param=x, Delta=D, g=(g,), lower=QQ(lower), rank=D.degree(),
                            formal_degree=D.degree())


def test_alpha_classes_at_and_near_the_bound():
    a = Symbol("alpha")
    e = QQ(1, 10**30)
    r = _response([a + 1,                     # exactly at alpha = -1: not realizable (zero stiffness)
                   a + 1 + QQ(1, 10**50),     # just below: not realizable
                   a + 1 - QQ(1, 10**50),     # just above: realizable
                   (a + 1) ** 2 - 2 * e * e,  # -1 +- sqrt(2) 1e-30, irrational: one on each side
                   2 * a - 1,                 # 1/2: realizable
                   a**2 - 2],                 # +-sqrt 2: roots of Delta too -> cancelled
                  [a - 3, a**2 - 2])
    got = [(c.root.exact, c.cls) for c in r[1].roots(10)]
    classes = [c for _, c in got]
    assert classes == ["cancelled", "non-realizable", "non-realizable", "non-realizable", "antiresonance",
                       "antiresonance", "antiresonance", "cancelled"]
    assert got[3] == (QQ(-1), "non-realizable")
    assert got[2] == (QQ(-1) - QQ(1, 10**50), "non-realizable")
    assert got[4] == (QQ(-1) + QQ(1, 10**50), "antiresonance")
    assert got[1][0] is None and got[5][0] is None  # -1 -+ sqrt(2) 1e-30 on either side of the bound
    # at 10 digits the two irrational roots print as -1.000000000 and cannot be told from the bound by
    # their digits: the class comes from the exact interval and the sign of the factor
    near = [c for c in r[1].roots(10) if c.root.exact is None and c.root.factor.degree() == 2
            and c.root.factor(QQ(-1)) != 0 and c.cls != "cancelled"]
    assert [c.text for c in near] == ["-1.000000000", "-1.000000000"]
    assert [c.cls for c in near] == ["non-realizable", "antiresonance"]
    assert [p.realizable for p in r.poles(10)] == [False, True, True]  # -sqrt2, sqrt2, 3


def test_beta_classes_at_and_near_zero():
    b = Symbol("beta")
    r = _response([b, b - QQ(1, 10**40), b**2 - 2 * QQ(1, 10**80), b + 5], [b - 1, b], "beta", 0)
    got = [(c.text[:6], c.cls) for c in r[1].roots(5)]
    assert got == [("-5.000", "non-realizable"), ("-1.414", "non-realizable"), ("0", "cancelled"),
                   ("1.0000", "antiresonance"), ("1.4142", "antiresonance")]
    r2 = _response([b, b - 1], [b - 2], "beta", 0)
    assert [(c.root.exact, c.cls) for c in r2[1].roots(5)] == [(0, "non-realizable"), (1, "antiresonance")]
    assert [p.realizable for p in _response([b], [b, b - 2], "beta", 0).poles(5)] == [False, True]


def test_identically_zero_is_exact():
    a = Symbol("alpha")
    r = RationalResponse(param=a, Delta=Poly(a + 2, a, domain=QQ), g=(Poly(0, a, domain=QQ),), lower=QQ(-1),
                         rank=1, formal_degree=1)
    assert r[1].identically_zero and tuple(r[1].roots(5)) == ()
    # a numerator with tiny but nonzero coefficients is not zero
    r = RationalResponse(param=a, Delta=Poly(a + 2, a, domain=QQ), g=(Poly(QQ(1, 10**300), a, domain=QQ),),
                         lower=QQ(-1), rank=1, formal_degree=1)
    assert not r[1].identically_zero


def test_structure_whose_g_has_a_root_exactly_at_alpha_minus_1():
    """Scaling the only spring to DOF 2 by (1 + alpha): at alpha = -1 DOF 2 is disconnected from the load."""
    from structures import chain

    from antires_sym.methods.modification import Modification

    s = chain([2, 3], [1, 1], load=[1, 0])  # spring 2 joins DOF 1 and DOF 2; load on DOF 1
    r = Modification((2,)).response(s, QQ(1, 2))
    roots = r[2].roots(20)
    assert [(c.root.exact, c.cls) for c in roots] == [(-1, "non-realizable")]
    assert r.at(-1)[1] == 0 and r.at(-1)[0] != 0  # exactly zero there, and alpha = -1 is not a pole


def test_design_whose_g_has_a_root_exactly_at_beta_0():
    """A tuned absorber (k2 = w^2 m2) already makes DOF 1 antiresonant: beta = 0 is a root, not a design."""
    from structures import chain

    from antires_sym.methods.appendant import point_mass
    from antires_sym.methods.design import Design

    s = chain([2, 1], [1, 4], load=[1, 0])  # k2 / m2 = 1/4 = w^2 at w = 1/2
    r = Design(point_mass(2, 1)).response(s, QQ(1, 2))
    cls = {c.root.exact: c.cls for c in r[1].roots(20) if c.root.exact is not None}
    assert cls[0] == "non-realizable"
    assert r.at(0)[0] == 0


def test_nearest_is_decided_by_balls_and_ties_go_to_the_smaller_root():
    from fractions import Fraction

    from antires_sym.roots import isolate, nearest

    rs = isolate([-2, 0, 1], dps=10)  # -sqrt 2 and sqrt 2 are exactly as far from 0
    assert nearest(rs, 0).text == "-1.414213562"
    assert nearest(rs, "1/10").text == "1.414213562"
    # (x^2 - 2)(x - 1.4142136) at 3 digits: from p0 = 1.41421358 the distances are
    # 1.76e-8 (sqrt 2) and 2.0e-8 (the rational root); the balls must be refined
    c = Fraction("1.4142136")
    rs = isolate([2 * c, -2, -c, 1], dps=3)
    pos = [r for r in rs if r.value > 0]
    assert len(pos) == 2
    assert nearest(pos, "1.41421358").exact is None  # sqrt 2
    assert Fraction(str(nearest(pos, "1.41421361").exact)) == c


def _nstr_reference(x, dps, guard=10, **kwargs):
    """The formatting ``mid_text`` replaces: nstr of the midpoint as an mpf at dps + guard digits."""
    man, exp = x.mid().man_exp()
    with mpmath.workdps(dps + guard):
        v = +mpmath.mpf((int(man), int(exp))) if int(man) else mpmath.mpf(0)
    return mpmath.nstr(v, dps, **kwargs)


def test_mid_text_is_the_bytes_of_nstr_on_many_values():
    """mid_text (no mpf, no workdps) prints what nstr of the rounded midpoint printed, byte for byte."""
    import random

    from antires_sym.roots.root import mid_text

    rng = random.Random(20261220)
    kwargs = [{}, {"min_fixed": -4, "max_fixed": 15, "strip_zeros": False}]
    n = 0
    with flint.ctx.workprec(300):
        values = [flint.arb(0), flint.arb(1), flint.arb(-1), flint.arb(10) ** 15, flint.arb("0.99999999999999995")]
        for _ in range(1500):
            man = rng.getrandbits(rng.choice((1, 8, 53, 120, 260))) * rng.choice((1, -1))
            values.append(flint.arb(man) * flint.arb(2) ** rng.randint(-300, 200))
        # decimal ties and near-ties after the first rounding: 9...95, 0.5 ulp of the dps-th digit
        for d in (3, 6, 15, 20):
            for k in range(1, 60):
                values.append(flint.arb(10 ** d - 1) + flint.arb(k) / 10 + flint.arb(2) ** -200)
                values.append(flint.arb(5 * 10 ** d + 5) / 10 ** (d + 1) * flint.arb(10) ** rng.randint(-8, 8))
    for x in values:
        for dps in (3, 6, 15, 20, 30):
            for kw in kwargs:
                kw = dict(kw, max_fixed=dps) if "max_fixed" in kw else kw
                assert mid_text(x, dps, **kw) == _nstr_reference(x, dps, **kw), (x, dps, kw)
                n += 1
    assert n > 15000


def test_isolating_interval_is_built_when_read_and_compare_decides_on_the_ball_first():
    """A root's interval is built from its enclosure when first read (the same interval), and compare
    decides a bound outside the enclosure without it, inside it by the interval: both give the exact sign."""
    from antires_sym.roots.root import _LAZY, _isolating_interval

    rs = isolate([-5, -3, 0, 0, 1], 12)  # two irrational real roots and a complex pair
    real = [r for r in rs if r.is_real]
    assert real and all(r._interval is _LAZY for r in real)
    for r in real:
        assert compare(r, r.enclosure.real.mid().str(3, radius=False)) in (-1, 1)  # far: the ball decides
    assert all(r._interval is _LAZY for r in real)
    for r in real:
        mid = Fraction(str(r.enclosure.real.mid().str(40, radius=False)))
        # a bound inside the ball: the interval decides (the sign from the root refined to 60 digits)
        with flint.ctx.workprec(300):
            fine = refine(r, 60).enclosure.real
            m = flint.arb(flint.fmpq(mid.numerator, mid.denominator))
            above, below = fine > m, fine < m
        assert (above or below) and compare(r, mid) == (1 if above else -1)
        assert r.interval == _isolating_interval(r.enclosure.real, r.factor) and r._interval is not _LAZY
        lo, hi = r.interval
        assert compare(r, lo) == 1 and compare(r, hi) == -1
    assert all(r.interval is None for r in rs if not r.is_real)
    assert isolate([1, 1], 5)[0].interval == (QQ(-1), QQ(-1))
    # a pickled root (Dask) carries its interval, read or not
    import pickle

    a, b = isolate([-2, 0, 1], 8), isolate([-2, 0, 1], 8)
    assert pickle.loads(pickle.dumps(b[1])).interval == a[1].interval is not None
