"""Responses that are rational functions of a design parameter (paper Eqs. 17, 40).

x_k(p) = g_k(p) / Delta(p), exact over QQ, p = alpha (Method 1) or beta
(Method 3).  Coefficients are ascending.  For each DOF the common factor of
g_k and Delta is cancelled exactly; every root of g_k is classified exactly:

``antiresonance``
    real, above the realizability bound (alpha > -1, beta > 0), Delta != 0;
``non-realizable``
    complex, or at or below the bound;
``cancelled``
    a root of Delta as well: the modified structure resonates there, and the
    root is never an antiresonance (the paper's criterion g_k = 0 alone would
    accept it).

Float evaluation (the convention every response of the package follows)
------------------------------------------------------------------------
``at_float(points, dofs=None)`` evaluates a response at many parameter
values at once in float64 (complex128 for complex points or coefficients)
and returns a NumPy array of shape ``(len(dofs), len(points))``: row i is
DOF ``dofs[i]`` (1-based; ``None``: every DOF in order), column j is
``points[j]``.  A one-DOF response (:class:`DofResponse`) returns shape
``(len(points),)``.  ``points`` is one-dimensional here (one parameter); a
response of several parameters takes ``points`` of shape
``(len(points), n_parameters)`` and keeps the same output shape.  Exact
responses are evaluated from the *cancelled* form n_k / d_k (g_k and Delta
with their common factor removed exactly), so a cancelled pole costs no
digits; a pole gives inf, and an identically zero DOF is 0 everywhere.  ``bound=True`` also returns an array of the same
shape with a rigorous-to-first-order bound on each value's relative error
(:meth:`DofResponse.at_float` says how it is derived); the values are within
1e-10 relative of the exact response wherever that bound is, i.e. away from
the poles and zeros of x_k.
"""

import html
from collections.abc import Sequence
from dataclasses import dataclass, field
from numbers import Integral

import flint
import mpmath
from sympy import QQ, Poly, Symbol, factor_list, latex

from .display import Result, coefficients, frame, jsonable, shown
from .errors import InputError, ResonanceError, UnknownDOFError
from .rational import as_rational
from .roots import compare, from_flint, isolate, isolate_factors, to_flint

__all__ = ["ClassifiedRoot", "RootTable", "DofResponse", "RationalResponse", "ComplexRationalResponse", "CLASSES",
           "ratio_rows", "Numerators", "FloatResponse", "alpha"]

CLASSES = ("antiresonance", "non-realizable", "cancelled")

alpha = Symbol("alpha")
"""Method 1's parameter (paper Eq. 7): the modified elements' property is scaled by (1 + alpha).

It is defined here, with the response types, because every exact engine of Method 1
(:mod:`antires_sym.engines`) returns a :class:`RationalResponse` in it;
``antires_sym.methods.modification.alpha`` is the same Symbol."""


@dataclass(frozen=True, repr=False)
class ClassifiedRoot(Result):
    """A certified root of a numerator (or of Delta) with its class.

    ``cls`` is one of :data:`CLASSES`, or ``"pole"`` for roots of Delta.
    ``realizable`` says whether the parameter is physically admissible
    (real and above the bound); for an antiresonance it is always True.
    """

    root: object
    cls: str
    realizable: bool

    @property
    def value(self):
        return self.root.value

    @property
    def text(self):
        return self.root.text

    @property
    def exact(self):
        """The root exactly when it is rational (a SymPy QQ element), else ``None``."""
        return self.root.exact

    def _repr_pretty_(self, p, cycle):
        p.text(f"{self.text}  {self.cls}" + (f"  (x{self.root.multiplicity})" if self.root.multiplicity > 1 else ""))

    def _summary(self):
        return f"{self.text} {self.cls}" + (f" (x{self.root.multiplicity})" if self.root.multiplicity > 1 else "")

    def _row(self):
        return {"value": self.text, "class": self.cls, "realizable": self.realizable, "radius": self.root.radius,
                "multiplicity": self.root.multiplicity}

    def to_dict(self):
        """JSON-ready: :meth:`Root.to_dict` with ``class`` and ``realizable``."""
        return {**self.root.to_dict(), "class": self.cls, "realizable": self.realizable}


class RootTable(tuple):
    """A tuple of :class:`ClassifiedRoot` that shows itself as a table (Jupyter, ``str``).

    It is a plain tuple otherwise (``==``, indexing, unpacking); ``param`` names
    the variable of the header.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> t = Modification((12, 19)).response(helicopter(), 60)[31].roots(dps=8)
    >>> for line in str(t).splitlines():
    ...     print(line[:40].rstrip())
    alpha         class           realizable
    -1.4690011    cancelled       no
    -0.99356311   antiresonance   yes
    -0.98683540   cancelled       no
    -0.76025257   antiresonance   yes
    >>> t == tuple(t), t[3].cls
    (True, 'antiresonance')
    """

    def __new__(cls, roots=(), param="p"):
        self = super().__new__(cls, roots)
        self.param = str(param)
        return self

    def _rows(self):
        for r in self:
            mult = f" (x{r.root.multiplicity})" if r.root.multiplicity > 1 else ""
            yield r.text, r.cls + mult, "yes" if r.realizable else "no", mpmath.nstr(r.root.radius, 2)

    def __str__(self):
        rows = [(self.param, "class", "realizable", "radius")] + list(self._rows())
        wv = max(len(a) for a, _, _, _ in rows)
        wc = max(len(b) for _, b, _, _ in rows)
        return "\n".join(f"{a:<{wv}}   {b:<{wc}}   {c:<10}   {d}".rstrip() for a, b, c, d in rows)

    def _repr_pretty_(self, p, cycle):
        p.text(str(self) if self else "(no roots)")

    def __repr__(self):
        counts = {}
        for r in self:
            counts[r.cls] = counts.get(r.cls, 0) + 1
        what = ", ".join(f"{n} {c}" for c, n in counts.items())
        return f"<RootTable {self.param}: {len(self)} roots{' (' + what + ')' if what else ''}>"

    def to_dict(self):
        """JSON-ready: ``{"param": ..., "roots": [ClassifiedRoot.to_dict(), ...]}``."""
        return {"param": self.param, "roots": [r.to_dict() for r in self]}

    def to_frame(self):
        """One row per root: value (float), class, realizable, radius, multiplicity (pandas)."""
        return frame([{self.param: r.root.value if r.root.is_real else complex(r.root.value), "class": r.cls,
                       "realizable": r.realizable, "radius": r.root.radius, "multiplicity": r.root.multiplicity}
                      for r in self])

    def _repr_html_(self):
        colors = {"antiresonance": "#1b9e77", "cancelled": "#7570b3", "pole": "#d62728"}
        head = "".join(f"<th>{h}</th>" for h in (self.param, "class", "realizable", "radius"))
        body = "".join(
            f"<tr><td style='font-family:monospace'>{v}</td>"
            f"<td style='color:{colors.get(r.cls, '#555')}'>{c}</td>"
            f"<td>{ok}</td><td>{rad}</td></tr>"
            for r, (v, c, ok, rad) in zip(self, self._rows(), strict=True))
        return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>" if self else "<i>no roots</i>"


def _dof_index(dof, N):
    """0-based index of a 1-based DOF of an N-DOF response, checked."""
    if isinstance(dof, Integral) and not isinstance(dof, bool):
        dof = int(dof)  # a NumPy integer too
    if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= N:
        raise UnknownDOFError(f"DOF {dof!r} is not a DOF of this response (DOF are 1..{N})")
    return dof - 1


def horner(poly, x):
    """poly(x) in the current mpmath precision (ascending Horner, no order hazard)."""
    acc = mpmath.mpf(0)
    for c in poly.rep.to_list():  # descending domain elements
        acc = acc * x + mpmath.mpf(int(c.numerator)) / int(c.denominator)
    return acc


def _decimal_latex(q, digits):
    """A rational as LaTeX decimal text, e.g. 1.92367 \\cdot 10^{-52}."""
    if q == 1:
        return "1"
    t = mpmath.nstr(mpmath.mpf(int(q.p)) / int(q.q), digits, min_fixed=-4, max_fixed=6)
    if "e" in t:
        m, e = t.split("e")
        t = f"{m} \\cdot 10^{{{int(e)}}}"
    return t


def _factors_latex(p, param, digits=6):
    """(leading coefficient, [LaTeX of each monic irreducible factor, powers included]).

    The factorization is exact (over QQ, python-flint); only the printed
    coefficients are rounded to ``digits`` significant digits.
    """
    f = to_flint(p)
    lc, factors = f.leading_coefficient(), f.factor()[1]  # factor()[0] is the content, not lc
    a = latex(param)
    out = []
    for q, e in factors:
        q = q / q.leading_coefficient()
        terms = []
        for i, c in reversed(list(enumerate(q.coeffs()))):
            if c == 0:
                continue
            mono = "" if i == 0 else a if i == 1 else f"{a}^{{{i}}}"
            mag = _decimal_latex(abs(c), digits)
            body = mono if (mag == "1" and mono) else f"{mag}\\,{mono}" if mono else mag
            terms.append(("-" if c < 0 else "+", body))
        text = " ".join(f"{sg} {b}" for sg, b in terms).lstrip("+ ")
        if text.startswith("- "):
            text = "-" + text[2:]
        text = f"\\left({text}\\right)" if len(terms) > 1 or e > 1 else text
        out.append(text + (f"^{{{e}}}" if e > 1 else ""))
    return lc, out


def _poly_latex(p, param, digits=6, extra=""):
    """p factored over QQ, coefficients shown to ``digits`` digits; ``extra`` appended (a grey factor)."""
    if p.is_zero:
        return "0"
    lc, fs = _factors_latex(p, param, digits)
    c = _decimal_latex(lc, digits)
    body = "\\,".join(fs) + extra
    if not body:
        return c
    return body if c == "1" else f"-{body}" if c == "-1" else f"{c}\\,{body}"


_U = 2.0 ** -53
"""Unit roundoff of float64."""


def _scaled_coeffs(poly):
    """(c, e): float64 ascending coefficients with poly = 2**e * sum_i c_i p**i, max |c_i| in [1, 2).

    Each c_i is the correctly rounded quotient of the exact (shifted)
    numerator and denominator (Python's int true division), so no coefficient
    overflows or underflows whatever the size of the exact rationals.
    """
    import numpy as np

    f = to_flint(poly)
    if f.is_zero():
        return np.zeros(1), 0
    num, den = f.numer().coeffs(), int(f.denom())
    top = max(c.bit_length() for c in num if c)  # fmpz.bit_length: of abs(c)
    e = top - 1 - den.bit_length()
    c = [(int(v) << max(0, -e)) / (den << max(0, e)) for v in num]
    m = max(abs(x) for x in c)
    if m >= 2.0:  # den's leading bits above the numerator's: one binade off
        c, e = [x / 2 for x in c], e + 1
    elif m < 1.0:
        c, e = [x * 2 for x in c], e - 1
    return np.array(c), e


def _horner(C, x, out):
    """Rows of ascending coefficients C (k x (d + 1)) at the points x (m,) into out (k x m): Horner's rule."""
    import numpy as np

    d = C.shape[1] - 1
    if d == 0:
        out[...] = C[:, :1]
        return out
    np.multiply(C[:, d:d + 1], x, out=out)
    out += C[:, d - 1:d]
    for i in range(d - 2, -1, -1):
        out *= x
        out += C[:, i:i + 1]
    return out


_CHUNK = 4096
"""Points per block of :func:`ratio_rows`: the k x block work arrays stay in cache."""


def as_points(points):
    """A 1-D float64 (or complex128) array of parameter values."""
    import numpy as np

    x = np.asarray(points)
    if x.ndim == 0:
        x = x.reshape(1)
    if x.ndim != 1:
        raise InputError(f"at_float takes a 1-D array of parameter values, got shape {x.shape}")
    if not (np.issubdtype(x.dtype, np.floating) or np.issubdtype(x.dtype, np.complexfloating)
            or np.issubdtype(x.dtype, np.integer)):
        raise InputError(f"at_float takes real or complex numbers, got dtype {x.dtype}")
    return x.astype(np.complex128 if np.iscomplexobj(x) else np.float64, copy=False)


def _stack(coefs):
    """Ascending coefficient vectors as the rows of one zero-padded matrix."""
    import numpy as np

    width = max(len(c) for c in coefs)
    A = np.zeros((len(coefs), width), dtype=np.result_type(*coefs))
    for i, c in enumerate(coefs):
        A[i, :len(c)] = c
    return A


def ratio_rows(A, k, idx, x, bound=False):
    """Rows 0..k-1 of A over rows idx of A, evaluated at x: (values k x m, relative bounds or None).

    A holds ascending float coefficients (real or complex), numerators in its
    first k rows, denominators after; ``idx[i]`` is the row of the
    denominator of numerator i.  Horner's rule, a block of points at a time
    (the work arrays stay in cache).  The bound is the first-order one of
    :meth:`DofResponse.at_float`: gamma_(2 deg + 2) (kappa_n + kappa_d) + u,
    with u replaced by 4u for complex arithmetic (a complex product is within
    sqrt(2) gamma_2 of exact, Higham, Lemma 3.5).  Float responses of other
    modules (and of other parameters) evaluate through this function too.
    """
    import numpy as np

    m = x.shape[0]
    dtype = np.result_type(A, x)
    y = np.empty((k, m), dtype=dtype)
    rel = np.empty((k, m)) if bound else None
    if bound:
        u = _U * (4 if np.iscomplexobj(A) or np.iscomplexobj(x) else 1)
        deg = A.shape[1] - 1
        gam = (2 * deg + 2) * u / (1 - (2 * deg + 2) * u)
        Aabs = np.abs(A)
    work = np.empty((A.shape[0], min(m, _CHUNK)), dtype=dtype)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for a in range(0, m, _CHUNK):
            b = min(m, a + _CHUNK)
            v = _horner(A, x[a:b], work[:, :b - a])
            np.divide(v[:k], v[idx], out=y[:, a:b])
            if bound:
                kap = _horner(Aabs, np.abs(x[a:b]), np.empty((A.shape[0], b - a))) / np.abs(v)
                np.multiply(kap[:k] + kap[idx], gam, out=rel[:, a:b])
                rel[:, a:b] += u
    if bound:
        rel[~np.isfinite(rel)] = np.inf
    return y, rel


def _quotients(nums, dens, x, bound):
    """n_k(x) / d_k(x) for lists of exact polynomials, d shared by many k: (values, bounds or None).

    Each polynomial is a Poly or a ``(re, im)`` pair of Polys (Gaussian
    coefficients).  Each distinct denominator (by identity: the DofResponse of
    DOF that cancel the same factor share one Poly object) is evaluated once.
    The scale 2**(e_n - e_d) is folded into the numerator's coefficients when
    that stays in range (|e| < 960), else applied to the row of results.
    """
    import numpy as np

    def scaled(q):
        if not isinstance(q, tuple):
            return _scaled_coeffs(q)
        (cr, er), (ci, ei) = _scaled_coeffs(q[0]), _scaled_coeffs(q[1])
        if not ci.any():
            return cr, er
        if not cr.any():
            return 1j * ci, ei
        e = max(er, ei)
        c = np.zeros(max(len(cr), len(ci)), dtype=complex)
        c[:len(cr)] += np.ldexp(cr, er - e)
        c[:len(ci)] += 1j * np.ldexp(ci, ei - e)
        return c, e

    k = len(nums)
    dkeys, dpos, dcoef, dexp = {}, [], [], []
    for d in dens:
        if id(d) not in dkeys:
            c, e = scaled(d)
            dkeys[id(d)] = len(dcoef)
            dcoef.append(c)
            dexp.append(e)
        dpos.append(dkeys[id(d)])
    ns = [scaled(n) for n in nums]
    A = _stack([c for c, _ in ns] + dcoef)
    shift = np.array([e - dexp[j] for (_, e), j in zip(ns, dpos, strict=True)], dtype=np.int64)
    inside = np.abs(shift) < 960
    A[:k][inside] = A[:k][inside] * np.ldexp(1.0, shift[inside, None])
    y, rel = ratio_rows(A, k, k + np.array(dpos, dtype=np.int64), x, bound)
    if not inside.all():
        y[~inside] = y[~inside] * np.ldexp(1.0, shift[~inside, None])
    _exact_near_poles(nums, dens, dpos, dcoef, x, y, rel)
    return y, rel


_NEAR_POLE = 1e-8
"""A denominator whose float value has a relative error bound above this is evaluated exactly."""


def _exact_near_poles(nums, dens, dpos, dcoef, x, y, rel):
    """Where float64 cannot tell a denominator from 0, evaluate the quotient exactly (in place).

    Horner's d^(p) is within gamma_(2 deg + 1) sum_i |d_i| |p|^i of d(p); where
    that bound is not below :data:`_NEAR_POLE` |d^(p)|, the float quotient may
    be +-inf (d^ = 0) or have few correct digits although the exact value is
    finite: a point within ~1e-8 (relative) of a pole.  There x_k = n(p)/d(p) is evaluated exactly (p
    is a binary float, an exact rational) and rounded once: the value is
    correctly rounded (rel = u), or +-inf only at an exact pole (d(p) = 0),
    or where the exact value is beyond the float range.
    """
    import numpy as np

    m = x.shape[0]
    if m == 0:
        return
    u = _U * (4 if np.iscomplexobj(x) or any(np.iscomplexobj(c) for c in dcoef) else 1)
    ax = np.abs(x)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for j, c in enumerate(dcoef):
            C = np.asarray(c).reshape(1, -1)
            deg = C.shape[1] - 1
            gam = (2 * deg + 2) * u / (1 - (2 * deg + 2) * u)
            v = _horner(C, x, np.empty((1, m), dtype=np.result_type(C, x)))[0]
            a = _horner(np.abs(C), ax, np.empty((1, m)))[0]
            rows = [i for i, dp in enumerate(dpos) if dp == j]
            bad = ~(np.abs(v) * _NEAR_POLE > gam * a) | ~np.isfinite(v)
            bad |= ~np.all(np.isfinite(y[rows]), axis=0)
            for t in np.nonzero(bad)[0]:
                p = _exact_point(x[t])
                d = _eval_exact(_exact_coeffs(dens[rows[0]]), p)
                for i in rows:
                    y[i, t] = _quotient_float(_eval_exact(_exact_coeffs(nums[i]), p), d, y.dtype)
                    if rel is not None:
                        rel[i, t] = u if np.isfinite(y[i, t]) else np.inf


def _exact_point(v):
    """A float or complex float as an exact (re, im) pair of fmpq."""
    from fractions import Fraction

    z = complex(v)
    return tuple(flint.fmpq(f.numerator, f.denominator) for f in (Fraction(z.real), Fraction(z.imag)))


def _exact_coeffs(q):
    """(real, imaginary) ascending fmpq coefficients of q: a Poly over QQ, a (re, im) pair of Polys, or a
    float/complex coefficient vector (read exactly: each binary float is a rational)."""
    from fractions import Fraction

    import numpy as np

    if isinstance(q, np.ndarray):
        fr = [Fraction(float(complex(c).real)) for c in q]
        fi = [Fraction(float(complex(c).imag)) for c in q]
        return ([flint.fmpq(f.numerator, f.denominator) for f in fr],
                [flint.fmpq(f.numerator, f.denominator) for f in fi])
    parts = q if isinstance(q, tuple) else (q, None)
    return (to_flint(parts[0]).coeffs() if parts[0] is not None else [],
            to_flint(parts[1]).coeffs() if parts[1] is not None else [])


def _eval_exact(coeffs, p):
    """q(p) exactly as an (re, im) pair of fmpq, from :func:`_exact_coeffs` and an exact point."""
    cr, ci = coeffs
    n = max(len(cr), len(ci))
    zero = flint.fmpq(0)
    re, im = zero, zero
    xr, xi = p
    for i in range(n - 1, -1, -1):  # Horner over the Gaussian rationals
        re, im = re * xr - im * xi, re * xi + im * xr
        re += cr[i] if i < len(cr) else zero
        im += ci[i] if i < len(ci) else zero
    return re, im


def _quotient_float(n, d, dtype):
    """The exact (re, im) quotient n / d rounded once to float (inf at d = 0)."""
    from fractions import Fraction

    import numpy as np

    nr, ni = n
    dr, di = d
    den = dr * dr + di * di
    if den == 0:
        return complex(np.inf, 0) if np.dtype(dtype).kind == "c" else np.inf
    qr, qi = (nr * dr + ni * di) / den, (ni * dr - nr * di) / den

    def f(q):
        try:
            return float(Fraction(int(q.p), int(q.q)))
        except OverflowError:
            return float("inf") if q > 0 else float("-inf")

    if np.dtype(dtype).kind == "c":
        return complex(f(qr), f(qi))
    return f(qr)


@dataclass(frozen=True, repr=False)
class DofResponse(Result):
    """x_k(p) for one DOF k: numerator and denominator after cancellation.

    Attributes
    ----------
    dof : int
        The paper's 1-based DOF number.
    g : Poly
        The numerator before cancellation (paper's g_k).
    numerator, denominator : Poly
        g_k / c and Delta / c with c = gcd(g_k, Delta).
    cancelled : Poly
        c, monic (1 when nothing cancels).
    Delta : Poly
        The common denominator before cancellation.
    lower : QQ
        Realizable parameters are real and > lower.
    """

    dof: int
    g: Poly
    numerator: Poly
    denominator: Poly
    cancelled: Poly
    Delta: Poly
    lower: object
    _cache: dict = field(default=None, repr=False, compare=False)

    def __post_init__(self):  # display only: the Polys show factored, 6-digit LaTeX (antires_sym.display.Poly)
        for name in ("g", "numerator", "denominator", "cancelled", "Delta"):
            object.__setattr__(self, name, shown(getattr(self, name)))

    @property
    def identically_zero(self):
        """True when x_k vanishes for every parameter value (e.g. by symmetry)."""
        return self.g.is_zero

    @property
    def param(self):
        return self.g.gen

    def roots(self, dps=30):
        """Every distinct root of g_k, certified to ``dps`` digits and classified.

        The roots of the cancelled factor come first in the list order of the
        real line like all others; each has class ``"cancelled"``.
        """
        if self.identically_zero:
            return RootTable((), self.param)
        # g = (g / c) c: factor the two parts (c is shared by many DOF, and its roots are cached)
        num, can = to_flint(self.numerator), to_flint(self.cancelled)
        fD = to_flint(self.Delta)
        can_factors = None
        if self._cache is not None:  # c is shared by most DOF: factored once
            key = ("factors", repr(can))
            can_factors = self._cache.get(key)
        if can_factors is None:
            can_factors = can.factor()[1]
            if self._cache is not None:
                self._cache[key] = can_factors
        out, divides = [], {}
        for r in isolate_factors(num.factor()[1] + can_factors, dps, cache=self._cache):
            if id(r.factor) not in divides:  # the roots of one factor share it (and the answer)
                divides[id(r.factor)] = (r.factor, fD % r.factor == 0)
            if divides[id(r.factor)][1]:
                out.append(ClassifiedRoot(r, "cancelled", False))
            elif r.is_real and compare(r, self.lower) > 0:
                out.append(ClassifiedRoot(r, "antiresonance", True))
            else:
                out.append(ClassifiedRoot(r, "non-realizable", False))
        return RootTable(out, self.param)

    def at_float(self, points, *, bound=False):
        """x_k at many parameter values in float64: numerator / denominator after cancellation.

        Parameters
        ----------
        points : array_like, shape (m,)
            Real (float64) or complex (complex128) parameter values.
        bound : bool
            Also return a bound on the relative error of each value.

        Returns
        -------
        numpy.ndarray, shape (m,)
            inf at a pole (a root of the cancelled denominator); 0 everywhere
            when x_k is identically zero.  With ``bound=True``, ``(values,
            rel)``.

        Notes
        -----
        Accuracy.  Each exact coefficient is rounded once to float64 (after an
        exact power-of-two scaling, so none overflows), then n and d are
        evaluated by Horner's rule.  For n of degree d_n, the computed value
        satisfies |n^(p) - n(p)| <= gamma_(2 d_n + 1) sum_i |n_i| |p|^i
        (Higham, *Accuracy and Stability of Numerical Algorithms*, Eq. 5.3,
        with the coefficient rounding folded in), and likewise for d, so that
        the relative error of x_k(p) is at most

            rel(p) = gamma_(2 deg + 2) (kappa_n(p) + kappa_d(p)) + u,
            kappa_q(p) = sum_i |q_i| |p|^i / |q(p)|,

        u = 2^-53, gamma_j = j u / (1 - j u), deg the larger degree; this is
        the ``rel`` returned (to first order in u).  kappa is O(1) away from
        the roots of n and d and grows like 1 / distance near them: away from
        the poles and zeros of x_k (kappa < 10^4, for the low degrees of
        Methods 1 and 3) the relative error is below 1e-10, which
        ``tests/test_at_float.py`` checks against exact rational evaluation.
        Evaluating the raw g_k / Delta instead would lose about
        log10(kappa) digits more next to a cancelled root (up to 8 on the
        paper's helicopter), which is why the cancelled form is used.

        Examples
        --------
        >>> from antires_sym.models import helicopter
        >>> from antires_sym.methods.modification import Modification
        >>> x31 = Modification((12, 19)).response(helicopter(), 60)[31]
        >>> y = x31.at_float([-0.5, 0.0, 0.5])
        >>> x0 = float(x31.g.eval(0))                 # x_31 of the unmodified structure (Delta(0) = 1)
        >>> y.shape, bool(abs(y[1] - x0) <= 1e-15 * abs(x0))
        ((3,), True)
        >>> bool(abs(x31.at_float(-0.7602525743114954)[0]) < 1e-20)      # the antiresonance
        True
        """
        import numpy as np

        x = as_points(points)
        if self.identically_zero:
            y = np.zeros(x.shape[0], dtype=x.dtype)
            return (y, np.zeros(x.shape[0])) if bound else y
        y, rel = _quotients([self.numerator], [self.denominator], x, bound)
        return (y[0], rel[0]) if bound else y[0]

    def antiresonances(self, dps=30):
        """Only the realizable antiresonances."""
        return RootTable((r for r in self.roots(dps) if r.cls == "antiresonance"), self.param)

    def factored(self):
        """(numerator factors, cancelled factors, denominator factors) as SymPy factor lists."""
        return tuple(factor_list(p.as_expr(), p.gen) if not p.is_zero else (0, [])
                     for p in (self.numerator, self.cancelled, self.denominator))

    def coeffs(self, part="numerator", order="ascending"):
        """Exact coefficients (Fractions) of ``part`` (``"g"``, ``"numerator"``, ``"denominator"``,
        ``"cancelled"``, ``"Delta"``) in ``order``: ``"ascending"`` (constant first, this package's and
        NumPy's ``polynomial`` order) or ``"descending"`` (SymPy's ``all_coeffs()``, python-control's,
        SciPy's)."""
        if part not in ("g", "numerator", "denominator", "cancelled", "Delta"):
            raise InputError(f"part {part!r}: expected g, numerator, denominator, cancelled or Delta")
        return coefficients(getattr(self, part), order)

    def _summary(self):
        a = self.param
        return (f"x_{self.dof}({a}): numerator degree {self.numerator.degree()}, denominator degree "
                f"{self.denominator.degree()}, {max(self.cancelled.degree(), 0)} cancelled")

    def _repr_html_(self):
        return f"<p>{self._repr_latex_()}</p>"

    def _row(self):
        return {"dof": self.dof, "g degree": self.g.degree(), "numerator degree": self.numerator.degree(),
                "denominator degree": self.denominator.degree(), "cancelled degree": self.cancelled.degree(),
                "lower": self.lower}

    def to_dict(self):
        """JSON-ready: exact ascending coefficients of g_k, the numerator, denominator and cancelled factor."""
        return {"dof": self.dof, "param": str(self.param), "order": "ascending", "lower": jsonable(self.lower),
                **{part: jsonable(self.coeffs(part)) for part in ("g", "numerator", "denominator", "cancelled")}}

    def _repr_latex_(self):
        """x_k = g_k / Delta, both factored; the common factor that cancels in grey.

        Coefficients are shown to 6 digits (the factorization itself is exact).
        """
        a = self.param
        if self.identically_zero:
            return f"$x_{{{self.dof}}}({latex(a)}) = 0$"
        grey = ""
        if self.cancelled.degree() > 0:
            grey = "\\,\\color{gray}{" + "\\,".join(_factors_latex(self.cancelled, a)[1]) + "}"
        num = _poly_latex(self.numerator, a, extra=grey)
        den = _poly_latex(self.denominator, a, extra=grey)
        return (f"$x_{{{self.dof}}}({latex(a)}) = \\frac{{g_{{{self.dof}}}}}{{\\Delta}} "
                f"\\approx \\frac{{{num}}}{{{den}}}$")


@dataclass(frozen=True, repr=False)
class RationalResponse(Result):
    """x(p) = g(p) / Delta(p) for every DOF of a structure (paper Eq. 17 / 40).

    Attributes
    ----------
    param : sympy.Symbol
        ``alpha`` or ``beta``.
    Delta : Poly
        det(I + p G): the common denominator; its roots are the poles.
    g : tuple of Poly
        g[k - 1] is the numerator of DOF k (before cancellation).
    lower : QQ
        Realizable parameters are real and > lower (-1 for alpha, 0 for beta).
    rank : int
        rank of the modification (the degree bound of Delta and g).
    formal_degree : int
        The paper's degree: the size of G (the number of DOF touched).
    labels : tuple of str
        DOF labels, for reports.
    description : str
    engine : str
        The exact engine that computed it: ``"dense"`` or ``"banded"`` (the
        receptance solve of :class:`~antires_sym.impedance.Receptance`) or
        ``"multimodular"`` (:mod:`~antires_sym.engines.multimodular`); ``""`` for a
        host that is not solved here (measured receptances).  Not compared by
        ``==`` (every engine gives the same response).
    """

    param: Symbol
    Delta: Poly
    g: tuple
    lower: object
    rank: int
    formal_degree: int
    labels: tuple = ()
    description: str = ""
    engine: str = field(default="", compare=False)
    _dof_cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    _root_cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    """Roots per (irreducible factor, dps), and (Delta / c, c) per common factor c."""

    def __post_init__(self):  # display only: Delta and g show factored, 6-digit LaTeX (antires_sym.display.Poly)
        object.__setattr__(self, "Delta", shown(self.Delta))
        g = self.g  # Numerators stay lazy: a large model's N numerators are built only when asked for
        object.__setattr__(self, "g", g.mapped(shown) if isinstance(g, Numerators) else tuple(shown(p) for p in g))

    @property
    def N(self):
        return len(self.g)

    @property
    def degree(self):
        """The actual degree of Delta (<= rank <= formal_degree)."""
        return self.Delta.degree()

    def _index(self, dof):
        return _dof_index(dof, self.N)

    def __getitem__(self, dof):
        """The :class:`DofResponse` of DOF ``dof`` (1-based), cancelled exactly."""
        k = self._index(dof)
        if dof not in self._dof_cache:
            g = self.g[k]
            if g.is_zero:
                one = Poly(1, self.param, domain=QQ)
                dr = DofResponse(dof, g, g, one, one, self.Delta, self.lower, self._root_cache)
            else:
                fg, fD = to_flint(g), to_flint(self.Delta)
                c = fg.gcd(fD)
                c = c / c.leading_coefficient()
                key = ("gcd", repr(c))  # most DOF share one c (the factor the load does not excite)
                if key not in self._root_cache:
                    self._root_cache[key] = (from_flint(fD / c, self.param), from_flint(c, self.param))
                den, can = self._root_cache[key]
                dr = DofResponse(dof, g, from_flint(fg / c, self.param), den, can,
                                 self.Delta, self.lower, self._root_cache)
            self._dof_cache[dof] = dr
        return self._dof_cache[dof]

    def roots(self, dof, dps=30):
        """Every classified root of g_dof; see :meth:`DofResponse.roots`."""
        return self[dof].roots(dps)

    def antiresonances(self, dof, dps=30):
        """Only the realizable antiresonances of DOF ``dof``."""
        return self[dof].antiresonances(dps)

    def poles(self, dps=30):
        """Roots of Delta: the parameters at which the modified structure resonates."""
        out = []
        for r in isolate(self.Delta, dps, cache=self._root_cache):
            ok = r.is_real and compare(r, self.lower) > 0
            out.append(ClassifiedRoot(r, "pole", ok))
        return RootTable(out, self.param)

    def at(self, p):
        """The exact response vector (list of QQ, DOF order) at a rational p.

        Raises :class:`ResonanceError` when Delta(p) = 0.
        """
        p = as_rational(p, str(self.param))
        fD = to_flint(self.Delta)
        fp = flint.fmpq(int(p.numerator), int(p.denominator))
        d = fD(fp)
        if d == 0:
            raise ResonanceError(f"{self.param} = {p} is a pole: Delta({p}) = 0, the modified structure resonates")
        return [QQ(int(v.p), int(v.q)) for v in (to_flint(gk)(fp) / d for gk in self.g)]

    def evaluate(self, p, dps=30):
        """The response vector as mpmath numbers at any (real or complex) p.

        For a root from :meth:`antiresonances` this is how "x_k is zero to the
        working precision" is checked; Horner's rule on ascending coefficients.
        """
        with mpmath.workdps(dps):
            d = horner(self.Delta, p)
            return [horner(gk, p) / d for gk in self.g]

    def at_float(self, points, dofs=None, *, bound=False):
        """x_k(p) for the DOF ``dofs`` at many parameter values p, in float64.

        Parameters
        ----------
        points : array_like, shape (m,)
            Real or complex parameter values.
        dofs : sequence of int, optional
            1-based DOF; default every DOF (1..N).
        bound : bool
            Also return the relative error bound of each value.

        Returns
        -------
        numpy.ndarray, shape (len(dofs), m)
            Row i is DOF ``dofs[i]``, evaluated from its cancelled form n_k / d_k
            (see :meth:`DofResponse.at_float` for the accuracy: within 1e-10
            relative away from poles and zeros).  With ``bound=True``,
            ``(values, rel)`` of the same shape.

        Each DOF is cancelled once (``self[k]``, cached); numerators are
        evaluated as one matrix and each distinct denominator once (most DOF
        share one), so all 44 DOF of the helicopter at 10^5 points take a few
        tens of milliseconds.

        Examples
        --------
        >>> from antires_sym.models import helicopter
        >>> from antires_sym.methods.modification import Modification
        >>> x = Modification((12, 19)).response(helicopter(), 60)
        >>> x.at_float([-0.5, 0.5]).shape, x.at_float([-0.5, 0.5], dofs=[31, 35]).shape
        ((44, 2), (2, 2))
        """
        import numpy as np

        x = as_points(points)
        dofs = list(range(1, self.N + 1)) if dofs is None else list(dofs)
        rs = [self[d] for d in dofs]
        live = [i for i, r in enumerate(rs) if not r.identically_zero]
        y = np.zeros((len(dofs), x.shape[0]), dtype=x.dtype)
        rel = np.zeros((len(dofs), x.shape[0])) if bound else None
        if live:
            v, b = _quotients([rs[i].numerator for i in live], [rs[i].denominator for i in live], x, bound)
            y[live] = v
            if bound:
                rel[live] = b
        return (y, rel) if bound else y

    def to_numpy(self):
        """Float coefficients: (Delta, g) with g an N x (deg + 1) array, ascending."""
        import numpy as np

        deg = max([self.Delta.degree()] + [gk.degree() for gk in self.g if not gk.is_zero])
        def row(p):
            c = [float(x) for x in reversed(p.rep.to_list())] if not p.is_zero else []
            return c + [0.0] * (deg + 1 - len(c))
        return np.array(row(self.Delta)), np.array([row(gk) for gk in self.g])

    def _summary(self):
        return (f"{self.description or 'response'}: {self.N} DOF, x({self.param}) of degree {self.degree} "
                f"(rank {self.rank}, formal degree {self.formal_degree})")

    def _repr_html_(self):
        return f"<p>{html.escape(self._summary())}</p><p>{self._repr_latex_()}</p>"

    def _rows(self):
        return [self[k]._row() for k in range(1, self.N + 1)]

    def to_dict(self):
        """JSON-ready: param, bound, rank, degrees, Delta and every g_k (exact ascending coefficients)."""
        return {"param": str(self.param), "description": self.description, "lower": jsonable(self.lower),
                "rank": self.rank, "formal_degree": self.formal_degree, "degree": self.degree, "order": "ascending",
                "Delta": jsonable(coefficients(self.Delta)),
                "g": [jsonable(coefficients(g)) for g in self.g], "labels": list(self.labels)}

    def plot(self, dof, ax=None, **kwargs):
        """|x_dof| against the parameter (:func:`antires_sym.plots.parameter_response`)."""
        from .plots import parameter_response

        return parameter_response(self, dof, ax=ax, **kwargs)

    def _repr_latex_(self):
        """Delta factored (coefficients to 6 digits), with degree, rank and formal degree."""
        a = latex(self.param)
        return (f"$\\Delta({a}) \\approx {_poly_latex(self.Delta, self.param)}$ "
                f"(degree {self.degree}, rank {self.rank}, formal degree {self.formal_degree})")


@dataclass(frozen=True, repr=False)
class ComplexRationalResponse(Result):
    """x(p) = g(p) / Delta(p) with Gaussian-rational coefficients (a damped structure).

    Each polynomial is a pair ``(re, im)`` of QQ polynomials, g = re + i im, so
    that for a real parameter p, abs(x_k(p))^2 = (re^2 + im^2)(p) / |Delta|^2(p)
    is a real rational function with exact QQ coefficients.

    Attributes are those of :class:`RationalResponse`, with ``Delta`` a pair and
    ``g`` a tuple of pairs.
    """

    param: Symbol
    Delta: tuple
    g: tuple
    lower: object
    rank: int
    formal_degree: int
    labels: tuple = ()
    description: str = ""

    @property
    def N(self):
        return len(self.g)

    def _index(self, dof):
        return _dof_index(dof, self.N)

    def amplitude_squared(self, dof):
        """(P, Q): abs(x_dof(p))^2 = P(p) / Q(p) for real p, exact QQ polynomials."""
        re, im = self.g[self._index(dof)]
        dre, dim = self.Delta
        return re**2 + im**2, dre**2 + dim**2

    def evaluate(self, p, dps=30):
        """The complex response vector as mpmath numbers at a (real or complex) p."""
        with mpmath.workdps(dps):
            d = horner(self.Delta[0], p) + 1j * horner(self.Delta[1], p)
            return [(horner(re, p) + 1j * horner(im, p)) / d for re, im in self.g]

    def at_float(self, points, dofs=None, *, bound=False):
        """x_k(p) for the DOF ``dofs`` at many parameter values, complex128, shape (len(dofs), m).

        g_k / Delta as they are (a damped response is not cancelled); the
        accuracy is that of :meth:`DofResponse.at_float` with 4u for u
        (complex arithmetic).  ``bound=True`` also returns the relative error
        bounds.
        """
        import numpy as np

        x = as_points(points)
        dofs = list(range(1, self.N + 1)) if dofs is None else list(dofs)
        gs = [self.g[self._index(d)] for d in dofs]
        live = [i for i, g in enumerate(gs) if not (g[0].is_zero and g[1].is_zero)]
        y = np.zeros((len(dofs), x.shape[0]), dtype=complex)
        rel = np.zeros((len(dofs), x.shape[0])) if bound else None
        if live:
            v, b = _quotients([gs[i] for i in live], [self.Delta] * len(live), x, bound)
            y[live] = v
            if bound:
                rel[live] = b
        return (y, rel) if bound else y

    def at(self, p):
        """The exact response (list of QQ_I) at a rational p; ResonanceError at a pole."""
        from sympy import QQ_I

        p = as_rational(p, str(self.param))
        def val(pair):
            return QQ_I(pair[0].eval(p), pair[1].eval(p))
        d = val(self.Delta)
        if d == QQ_I.zero:
            raise ResonanceError(f"{self.param} = {p} is a pole: Delta({p}) = 0")
        return [val(pair) / d for pair in self.g]

    def _summary(self):
        return (f"{self.description or 'damped response'}: {self.N} DOF, x({self.param}) over QQ_I "
                f"(rank {self.rank}, formal degree {self.formal_degree})")

    def _row(self):
        return {"param": str(self.param), "N": self.N, "rank": self.rank, "formal degree": self.formal_degree,
                "Delta degree": max(self.Delta[0].degree(), self.Delta[1].degree()), "lower": self.lower}

    def to_dict(self):
        """JSON-ready: Delta and each g_k as (re, im) exact ascending coefficients."""
        def pair(p):
            return {"re": jsonable(coefficients(p[0])), "im": jsonable(coefficients(p[1]))}

        return {"param": str(self.param), "description": self.description, "lower": jsonable(self.lower),
                "rank": self.rank, "formal_degree": self.formal_degree, "order": "ascending",
                "Delta": pair(self.Delta), "g": [pair(g) for g in self.g]}

    def plot(self, dof, ax=None, **kwargs):
        """|x_dof| against the parameter (:func:`antires_sym.plots.parameter_response`)."""
        from .plots import parameter_response

        return parameter_response(self, dof, ax=ax, **kwargs)


class Numerators(Sequence):
    """The numerators g_1..g_N, each built on first access and then kept.

    A large model asks for a few DOF; building all N numerators (each a row of
    R[:, m] C U with big rationals) would cost N times as much.  Behaves as a
    tuple: indexing (0-based, like ``g[k - 1]`` for DOF k), iteration, ``==``.
    ``build_many(indices) -> {index: numerator}``, when given, builds the
    missing ones of a slice or an iteration together (the multimodular engine
    does all of them in one run).
    """

    def __init__(self, N, build, build_many=None):
        self._N, self._build, self._build_many, self._cache = N, build, build_many, {}

    def __len__(self):
        return self._N

    def mapped(self, f):
        """The same numerators with ``f`` applied to each as it is built (the lazy ``map``)."""
        build_many = None if self._build_many is None else \
            (lambda ks: {k: f(v) for k, v in self._build_many(ks).items()})
        out = Numerators(self._N, lambda k: f(self._build(k)), build_many)
        out._cache.update({k: f(v) for k, v in self._cache.items()})
        return out

    def _fill(self, indices):
        missing = [i for i in indices if i not in self._cache]
        if self._build_many is not None and len(missing) > 1:
            self._cache.update(self._build_many(missing))

    def __iter__(self):
        self._fill(range(self._N))
        return (self[i] for i in range(self._N))

    def __getitem__(self, k):
        if isinstance(k, slice):
            idx = range(*k.indices(self._N))
            self._fill(idx)
            return tuple(self[i] for i in idx)
        if k < 0:
            k += self._N
        if not 0 <= k < self._N:
            raise IndexError(k)
        if k not in self._cache:
            self._cache[k] = self._build(k)
        return self._cache[k]

    def __eq__(self, other):
        if not isinstance(other, Sequence) or len(other) != self._N:
            return False
        return all(a == b for a, b in zip(self, other, strict=True))

    def __hash__(self):
        return hash(tuple(self))

    def __repr__(self):
        return f"Numerators({self._N} DOF, {len(self._cache)} built)"


@dataclass(frozen=True, repr=False)
class FloatResponse(Result):
    """Float counterpart of :class:`~antires_sym.response.RationalResponse`.

    ``Delta`` (ascending) and ``g`` (N x (deg + 1), ascending) as NumPy arrays.
    """

    Delta: object  # numpy.ndarray (NumPy is imported lazily)
    g: object
    lower: float = -1.0

    def _summary(self):
        return f"float x(alpha): {len(self.g)} DOF, degree {self.degree}"

    def _row(self):
        return {"N": len(self.g), "degree": self.degree, "lower": self.lower}

    def to_dict(self):
        """JSON-ready: ascending float coefficients of Delta and g."""
        return {"order": "ascending", "lower": jsonable(float(self.lower)),
                "Delta": jsonable([float(c) for c in self.Delta]),
                "g": [jsonable([float(c) for c in row]) for row in self.g]}

    @property
    def degree(self):
        return len(self.Delta) - 1

    def roots(self, dof):
        """numpy roots of g_dof (all of them, uncertified, unclassified)."""
        import numpy as np
        c = np.trim_zeros(self.g[dof - 1], "b")
        return np.polynomial.polynomial.polyroots(c) if len(c) > 1 else np.array([])

    def poles(self):
        import numpy as np
        return np.polynomial.polynomial.polyroots(self.Delta)

    def at(self, p):
        """The float response vector at one parameter value p (see :meth:`at_float` for many)."""
        import numpy as np
        powers = p ** np.arange(len(self.Delta))
        return (self.g @ powers) / (self.Delta @ powers)

    def at_float(self, points, dofs=None, *, bound=False):
        """g_k(p) / Delta(p) at many p: shape (len(dofs), len(points)), the package's convention.

        ``dofs`` are 1-based (default all).  The coefficients are already
        float, so this is Horner's rule on them (no cancellation is possible
        in float); ``bound=True`` adds the relative bound of
        :func:`~antires_sym.response.ratio_rows` for *these* coefficients (it
        does not include their own error).

        Examples
        --------
        >>> from antires_sym.models import helicopter
        >>> from antires_sym.methods.modification import Modification
        >>> fr = Modification((12, 19)).response_float(helicopter(), 60, reduce_rank=True)
        >>> fr.at_float([-0.5, 0.0, 0.5], dofs=[31]).shape
        (1, 3)
        """
        import numpy as np

        x = as_points(points)
        rows = np.arange(self.g.shape[0]) if dofs is None else \
            np.array([_dof_index(d, self.g.shape[0]) for d in dofs], dtype=np.int64)
        width = max(self.g.shape[1], len(self.Delta))
        A = np.zeros((len(rows) + 1, width), dtype=np.result_type(self.g, self.Delta))
        A[:-1, :self.g.shape[1]] = self.g[rows]
        A[-1, :len(self.Delta)] = self.Delta
        y, rel = ratio_rows(A, len(rows), np.full(len(rows), len(rows)), x, bound)
        # next to a root of Delta (a pole, or one that g_k shares: no cancellation in float) the quotient
        # of these coefficients is evaluated exactly: finite wherever it is, correctly rounded
        _exact_near_poles(list(A[:-1]), [A[-1]] * len(rows), [0] * len(rows), [A[-1]], x, y, rel)
        return (y, rel) if bound else y
