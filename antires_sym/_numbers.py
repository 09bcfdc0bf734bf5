"""Numbers for machines and people: one encoding of a real value, shared by ``to_dict()`` and ``--json``.

:func:`number` gives ``{"value": <JSON number>, "text": <correctly rounded decimal>, "exact": "p/q"}``:
``value`` is the nearest float64 (``None`` where the value is beyond the float range), ``text`` the
value correctly rounded to ``dps`` significant digits (half to even), and ``exact`` is present only
when the value is an exact rational.

>>> from fractions import Fraction
>>> number(Fraction(-3, 5), dps=5)
{'value': -0.6, 'text': '-0.6', 'exact': '-3/5'}
>>> number(Fraction(2, 3), dps=4, exact=False)
{'value': 0.6666666666666666, 'text': '0.6667'}
>>> import mpmath
>>> number(mpmath.mpf(10) ** 400, dps=3)
{'value': None, 'text': '1e+400'}
>>> number(mpmath.mpf("-0.75"), dps=3)
{'value': -0.75, 'text': '-0.75'}
>>> decimal_text(mpmath.mpf(2) / 3, 5), decimal_text(123456789, 3), decimal_text(2.5e-7, 15)
('0.66667', '1.23e+08', '2.5e-07')
>>> decimal_text(Fraction(1, 3), 3), decimal_text(0, 3), decimal_text(Fraction(-25, 10), 1)
('0.333', '0', '-2')

A complex value (an ``mpc``, a Python ``complex`` or a pair ``(re, im)``) is
``{"re": float, "im": float, "text": "a + bj"[, "exact": ["p/q", "p/q"]]}``:

>>> complex_number((Fraction(1, 2), Fraction(-3)), dps=5)
{'re': 0.5, 'im': -3.0, 'text': '0.5 - 3j', 'exact': ['1/2', '-3']}
>>> value(Fraction(3, 4))["exact"], value(mpmath.mpc(1, 2), dps=3)["text"]
('3/4', '1 + 2j')
"""

import decimal
import math
import re
from fractions import Fraction

import mpmath as _mpmath

__all__ = ["number", "complex_number", "value", "decimal_text", "exact_text", "numbers_in", "to_fraction", "Real"]


def to_fraction(value):
    """The exact value of a real number as a :class:`~fractions.Fraction`: int, float (its binary
    value), Fraction, SymPy/flint rationals (anything with ``numerator`` and ``denominator``), and
    mpmath ``mpf`` (its binary value).  ``None`` for NaN and infinities."""
    if isinstance(value, Fraction):
        return value
    if isinstance(value, bool):
        return Fraction(int(value))
    if isinstance(value, int):
        return Fraction(value)
    if isinstance(value, float):
        return Fraction(value) if math.isfinite(value) else None
    if hasattr(value, "numerator") and hasattr(value, "denominator"):
        return Fraction(int(value.numerator), int(value.denominator))
    man_exp = getattr(value, "man_exp", None)  # mpmath mpf
    if man_exp is not None:
        if not value.ae(value) or value in (value.context.inf, value.context.ninf):
            return None
        man, exp = man_exp  # mpmath's man_exp is (abs(mantissa), exponent): the sign is _mpf_[0]
        sign = -1 if getattr(value, "_mpf_", (0,))[0] else 1
        return sign * Fraction(int(man)) * (Fraction(2) ** int(exp))
    raise TypeError(f"not a real number: {value!r}")


def decimal_text(value, dps):
    """``value`` correctly rounded to ``dps`` significant digits (half to even), as decimal text; a
    plain fixed-point form while the exponent is moderate, else scientific (``1e+400``); trailing zeros dropped, as
    ``mpmath.nstr`` drops them."""
    q = to_fraction(value)
    if q is None:
        return "nan" if value != value else ("inf" if value > 0 else "-inf")
    if q == 0:
        return "0"
    ctx = decimal.Context(prec=dps, rounding=decimal.ROUND_HALF_EVEN, Emax=decimal.MAX_EMAX,
                          Emin=decimal.MIN_EMIN)
    d = ctx.divide(decimal.Decimal(q.numerator), decimal.Decimal(q.denominator))
    exponent = d.adjusted()
    if -5 <= exponent < max(dps, 1):
        return _strip(format(d, "f"))
    mant, _, e = format(d, "e").replace("E", "e").partition("e")
    return f"{_strip(mant)}e{int(e) + 0:+03d}"


def _strip(text):
    # trailing zeros say nothing about precision here (dps does): printed as mpmath.nstr prints
    return text.rstrip("0").rstrip(".") if "." in text else text


def _int_text(n):
    # Python refuses str() of an int beyond 4300 digits (sys.int_info.default_max_str_digits); Decimal does not
    return str(n) if n.bit_length() < 14000 else format(decimal.Decimal(n), "f")


def exact_text(value):
    """The exact rational ``"p/q"`` (``"p"`` when q = 1) of a real value, at any size.

    >>> exact_text(Fraction(-3, 5)), exact_text(7), len(exact_text(Fraction(1, 10 ** 20000)))
    ('-3/5', '7', 20003)
    """
    q = to_fraction(value)
    return _int_text(q.numerator) if q.denominator == 1 else f"{_int_text(q.numerator)}/{_int_text(q.denominator)}"


#: Keys of the library's ``to_dict()`` objects whose string values are text, never numbers.
TEXT_KEYS = frozenset({"name", "label", "labels", "what", "scales", "description", "note", "notes", "reason", "box",
                       "enclosure", "kind", "class", "property", "model", "parameter", "engine", "system", "status",
                       "executor", "out", "variable", "schema", "figure", "quantity", "printed", "computed",
                       "difference", "conversion", "exactness", "file", "mass_model", "dofs", "load"})
#: Keys whose decimal text is an exact input (a target frequency, a base value): they carry ``exact`` too.
EXACT_KEYS = frozenset({"w", "Omega", "base", "w_range"})
_DECIMAL = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_COMPLEX = re.compile(r"^([+-]?[\d.]+(?:[eE][+-]?\d+)?)\s*([+-])\s*([\d.]+(?:[eE][+-]?\d+)?)j$")


def numbers_in(obj, key=None):
    """A ``to_dict()`` of decimal text made JSON numbers (the library's results and ``--json``): every
    numeric text a JSON number with that text (the library's correctly rounded digits), ``exact`` for the
    exact inputs (:data:`EXACT_KEYS`); the
    text fields (:data:`TEXT_KEYS`) are left as they are, and so is a number object already made
    (``{"value"|"re", "text", ...}``): the conversion is idempotent.

    >>> numbers_in({"w": "60", "radius": "3.2e-15", "note": "60", "x": {"value": 0.5, "text": "0.5"}})
    {'w': {'value': 60.0, 'text': '60', 'exact': '60'}, 'radius': {'value': 3.2e-15, 'text': '3.2e-15'}, \
'note': '60', 'x': {'value': 0.5, 'text': '0.5'}}
    """
    if isinstance(obj, dict):
        if "text" in obj and ("value" in obj or "re" in obj):  # already a number object
            return obj
        return {k: v if k in TEXT_KEYS else numbers_in(v, k) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [numbers_in(v, key) for v in obj]
    if not isinstance(obj, str):
        return obj
    text = obj.strip()
    if _DECIMAL.match(text):
        try:
            v = float(text)
        except OverflowError:
            v = None
        out = {"value": v if v is None or abs(v) != float("inf") else None, "text": text}
        if key in EXACT_KEYS:
            out["exact"] = exact_text(Fraction(text))
        return out
    m = _COMPLEX.match(text)
    if m:
        im = float(m.group(3)) * (-1 if m.group(2) == "-" else 1)
        return {"re": float(m.group(1)), "im": im, "text": text}
    return obj


def number(value, *, dps=15, exact=None):
    """A real value for JSON: ``{"value": float or None, "text": str[, "exact": "p/q"]}``.

    Parameters
    ----------
    value : int, float, Fraction, SymPy/flint rational or mpmath mpf
    dps : int
        Significant digits of ``text``.
    exact : bool, optional
        Include ``"exact"``; by default for rationals (int, Fraction, SymPy/flint) and not for
        floats or mpmath numbers, whose exact binary value is rarely what is meant.
    """
    q = to_fraction(value)
    if exact is None:
        exact = not isinstance(value, float) and getattr(value, "man_exp", None) is None
    if q is None:
        out = {"value": None, "text": decimal_text(value, dps)}
    else:
        try:
            f = float(q)
        except OverflowError:
            f = None
        out = {"value": f, "text": decimal_text(q, dps)}
        if exact:
            out["exact"] = exact_text(q)
    return out


def _parts(z):
    """(re, im) of a complex value: an mpmath ``mpc``, a Python ``complex``, flint ``acb`` midpoint or a pair."""
    if isinstance(z, tuple) and len(z) == 2:
        return z
    if hasattr(z, "x") and hasattr(z, "y"):  # a Gaussian rational of SymPy's QQ_I
        return z.x, z.y
    if isinstance(z, complex):
        return z.real, z.imag
    if hasattr(z, "real") and hasattr(z, "imag"):
        return z.real, z.imag
    raise TypeError(f"not a complex number: {z!r}")


def complex_number(z, *, dps=15, exact=None):
    """A complex value for JSON: ``{"re": float, "im": float, "text": "a + bj"[, "exact": [re, im]]}``
    (``exact``: both parts' ``"p/q"``, as :func:`number` decides for real values)."""
    re_, im_ = _parts(z)
    a, b = number(re_, dps=dps, exact=exact), number(im_, dps=dps, exact=exact)
    if b["text"].startswith("-"):
        text = f"{a['text']} - {b['text'][1:]}j"
    else:
        text = f"{a['text']} + {b['text']}j"
    out = {"re": a["value"], "im": b["value"], "text": text}
    if "exact" in a and "exact" in b:
        out["exact"] = [a["exact"], b["exact"]]
    return out


def value(v, *, dps=15, exact=None):
    """:func:`number` of a real value, :func:`complex_number` of a complex one."""
    if isinstance(v, complex) or (isinstance(v, tuple) and len(v) == 2) or (hasattr(v, "x") and hasattr(v, "y")) or \
            (hasattr(v, "imag") and getattr(v, "imag", 0) != 0 and not hasattr(v, "numerator")):
        return complex_number(v, dps=dps, exact=exact)
    if hasattr(v, "imag") and hasattr(v, "real") and not hasattr(v, "numerator") \
            and getattr(v, "man_exp", None) is None:
        v = v.real  # an mpc (or complex) with a zero imaginary part
    return number(v, dps=dps, exact=exact)


def _real(mpf_value, text, exact):
    return Real(text, exact=exact, _mpf=mpf_value)


class Real(_mpmath.mpf):
    """A real number that is an mpmath ``mpf`` and keeps its decimal ``text`` and, when known, its
    ``exact`` rational value (a :class:`~fractions.Fraction`).

    Results give their decimal values as ``Real``: arithmetic, comparisons and ``float()`` are
    mpmath's (the value of ``text`` at its own precision), ``str()`` and ``format()`` give
    ``text`` (so printed tables are unchanged), ``.exact`` is the exact value or ``None``.

    >>> x = Real("-0.760252574311495")
    >>> x < 0, str(x), x.exact, float(x)
    (True, '-0.760252574311495', None, -0.760252574311495)
    >>> y = Real("-0.6", exact=Fraction(-3, 5))
    >>> y.exact, f"{y:>6}", y + 1 == _mpmath.mpf("0.4")
    (Fraction(-3, 5), '  -0.6', True)
    """

    def __new__(cls, text, exact=None, _mpf=None):
        text = str(text)
        if _mpf is None:
            digits = sum(ch.isdigit() for ch in text.partition("e")[0].partition("E")[0])
            with _mpmath.workdps(max(digits, 15) + 5):
                _mpf = _mpmath.mpf(text)._mpf_
        self = _mpmath.mpf.__new__(cls)
        self._mpf_ = _mpf
        self.text = text
        self.exact = None if exact is None else to_fraction(exact)
        return self

    def __str__(self):
        return self.text

    def __repr__(self):
        return self.text

    def __format__(self, spec):
        return format(self.text, spec)

    def __reduce__(self):
        return _real, (self._mpf_, self.text, self.exact)

    def __eq__(self, other):
        if isinstance(other, str):  # backward compatible: the value used to be its text
            return self.text == other
        return _mpmath.mpf.__eq__(self, other)

    def __ne__(self, other):
        return not self == other

    def __hash__(self):
        return _mpmath.mpf.__hash__(self)

    def to_dict(self, dps=None):
        """:func:`number` of the value: ``text`` as printed, ``exact`` when known."""
        out = number(self.exact if self.exact is not None else _mpmath.mpf(self), dps=dps or 15)
        out["text"] = self.text
        return out
