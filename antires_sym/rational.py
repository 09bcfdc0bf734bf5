"""Exact rationals from user input.

Users write numbers as decimals (``0.296``, ``3e7``).  They become exact
rationals from their *decimal text*: ``"0.296"`` is 37/125, never the binary
double nearest to it.  A Python ``float`` is read through its shortest
round-trip decimal text (``repr``), which is the text a user typed for every
literal with at most 15 significant digits.

Bounded work
------------
Text is parsed without ever building a number larger than it says: a
decimal exponent or a numerator/denominator of more than :data:`MAX_DIGITS`
digits is refused before any arithmetic (``"1e100000000"`` would otherwise
build a 10^8-digit integer).  Physical inputs (frequencies, stiffnesses,
masses, lengths, loads) are also checked against the magnitude range
10^-:data:`MAX_EXPONENT` .. 10^:data:`MAX_EXPONENT` (``bounded=True``): beyond
it no model in any unit system is meant, and the exact engine's numbers
(and root clusters) grow with the exponent -- 1e400 next to 1 makes
polynomials whose roots agree to 400 digits, which take root isolation
minutes.
"""

import re
from decimal import Decimal
from numbers import Complex, Integral, Rational, Real

from sympy import QQ

from .errors import InvalidValueError

__all__ = ["as_rational", "MAX_DIGITS", "MAX_EXPONENT"]

#: The most digits of a numerator, denominator or decimal exponent parsed from text.
MAX_DIGITS = 20000

#: Physical values (``bounded=True``) are 0 or 10^-MAX_EXPONENT <= abs(value) <= 10^MAX_EXPONENT.
MAX_EXPONENT = 30

_DECIMAL = re.compile(r"([+-]?)([0-9]*)(?:\.([0-9]*))?(?:[eE]([+-]?[0-9]+))?")
_FRACTION = re.compile(r"([+-]?[0-9]+)\s*/\s*([+-]?[0-9]+)")
_LIMIT = QQ(10) ** MAX_EXPONENT


def as_rational(value, name="value", *, positive=False, nonzero=False, bounded=False):
    """Return ``value`` as an exact rational in SymPy's field QQ.

    Parameters
    ----------
    value : int, str, fractions.Fraction, decimal.Decimal, float, NumPy scalar, sympy Rational or QQ element
        A decimal or fraction text (``"0.296"``, ``"3e7"``, ``"1/3"``) is read
        exactly; a float (also ``numpy.float64``) is read through its shortest
        round-trip text, a ``numpy.float32`` through NumPy's (``0.1``), NumPy
        integers exactly.
    name : str
        What the number is, for the error message.
    positive, nonzero : bool
        Require ``value > 0`` or ``value != 0``.
    bounded : bool
        A physical value: require 0 or 10^-30 <= abs(value) <= 10^30
        (:data:`MAX_EXPONENT`).

    Raises
    ------
    InvalidValueError
        For NaN, infinities, text that is not a number (or has more than
        :data:`MAX_DIGITS` digits), a violated sign or magnitude.

    Examples
    --------
    >>> as_rational("0.296")
    37/125
    >>> as_rational(3e7)
    30000000
    >>> as_rational("-1/3")
    -1/3
    >>> import numpy as np
    >>> as_rational(np.float64(0.5)), as_rational(np.int64(31))
    (1/2, 31)
    >>> as_rational("1e400", "EI1", bounded=True)
    Traceback (most recent call last):
    ...
    antires_sym.errors.InvalidValueError: EI1 = '1e400' is outside the supported range 1e-30 <= abs(value) <= 1e+30
    """
    q = _parse(value, name)
    if positive and q <= 0:
        raise InvalidValueError(f"{name} must be positive, got {value!r}")
    if nonzero and q == 0:
        raise InvalidValueError(f"{name} must be nonzero, got {value!r}")
    if bounded and q != 0 and not (1 / _LIMIT <= abs(q) <= _LIMIT):
        raise InvalidValueError(f"{name} = {_short(value)} is outside the supported range "
                                f"1e-{MAX_EXPONENT} <= abs(value) <= 1e+{MAX_EXPONENT}")
    return q


def _int(text, name, value):
    """An integer from a digit string of at most MAX_DIGITS digits (Python's own limit is 4300)."""
    digits = text.lstrip("+-").lstrip("0")
    if len(digits) > MAX_DIGITS:
        raise InvalidValueError(f"{name}: {_short(value)} has more than {MAX_DIGITS} digits")
    if len(digits) <= 4000:
        return int(text)
    import flint

    return int(flint.fmpz(text.lstrip("+")))


def _short(value):
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:40]}...{text[-10:]} ({len(text)} characters)"


def _parse_text(value, name):
    text = value.strip()
    m = _FRACTION.fullmatch(text)
    if m:
        p, q = _int(m.group(1), name, value), _int(m.group(2), name, value)
        if q == 0:
            raise InvalidValueError(f"{name} must be a finite decimal or fraction, got {_short(value)} "
                                    "(a zero denominator)")
        return QQ(p, q)
    m = _DECIMAL.fullmatch(text)
    if not m or not (m.group(2) or m.group(3)):
        raise InvalidValueError(f"{name} must be a finite decimal or fraction, got {_short(value)}")
    sign, whole, frac, exp = m.group(1), m.group(2), m.group(3) or "", m.group(4) or "0"
    if len(exp.lstrip("+-").lstrip("0")) > len(str(MAX_DIGITS)) or abs(int(exp)) > MAX_DIGITS:
        raise InvalidValueError(f"{name}: the exponent of {_short(value)} is beyond +/-{MAX_DIGITS}")
    mantissa = _int(sign + (whole + frac or "0"), name, value)
    e = int(exp) - len(frac)
    if mantissa == 0:
        return QQ(0)
    if abs(e) > MAX_DIGITS:
        raise InvalidValueError(f"{name}: {_short(value)} has more than {MAX_DIGITS} digits")
    return QQ(mantissa * 10**e) if e >= 0 else QQ(mantissa, 10**-e)


def _parse(value, name):
    if type(value).__module__ == "numpy":
        value = _from_numpy(value, name)
    if isinstance(value, bool):
        raise InvalidValueError(f"{name} must be a number, got {value!r}")
    if type(value) is type(QQ(1)):
        return value
    if isinstance(value, Integral):
        return QQ(int(value))
    if isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise InvalidValueError(f"{name} must be finite, got {value!r}")
        value = float.__repr__(value)  # the shortest round-trip text (a NumPy float64's repr is "np.float64(...)")
    if isinstance(value, Rational):
        return QQ(int(value.numerator), int(value.denominator))
    if isinstance(getattr(value, "text", None), str) and hasattr(value, "_mpf_"):  # a Real: exact value, or text
        value = value.exact if value.exact is not None else value.text
        if not isinstance(value, str):
            return QQ(int(value.numerator), int(value.denominator))
    if isinstance(value, str):
        return _parse_text(value, name)
    if isinstance(value, Decimal):
        if not value.is_finite():
            raise InvalidValueError(f"{name} must be finite, got {value!r}")
        return _parse_text(str(value), name)
    if isinstance(value, complex) or (isinstance(value, Complex) and not isinstance(value, Real)):
        raise InvalidValueError(f"{name} must be a real number, got {value!r}")
    try:  # sympy.Rational, sympy.Integer, and other exact number types
        p, q = int(value.p), int(value.q)
    except (AttributeError, TypeError, ValueError):
        what = type(value).__name__
        raise InvalidValueError(f"{name} must be a number (int, decimal text, fraction, float), got {_short(value)} "
                                f"of type {what}") from None
    return QQ(p, q)


def _from_numpy(value, name):
    """A NumPy scalar (or 0-d array) as the Python number it holds: float64 and float32 through their
    shortest text (``str``: float32(0.1) is 0.1, as typed), integers exactly, booleans refused."""
    import numpy as np

    if isinstance(value, np.ndarray):
        if value.ndim != 0:
            raise InvalidValueError(f"{name} must be one number, got an array of shape {value.shape}")
        value = value[()]
    if isinstance(value, np.bool_):
        raise InvalidValueError(f"{name} must be a number, got {value!r}")
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        if not np.isfinite(value):
            raise InvalidValueError(f"{name} must be finite, got {float(value)!r}")
        return str(value) if not isinstance(value, np.float64) else float(value)
    if isinstance(value, np.complexfloating):
        raise InvalidValueError(f"{name} must be a real number, got {complex(value)!r}")
    return value
