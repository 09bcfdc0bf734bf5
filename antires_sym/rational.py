"""Exact rationals from user input.

Users write numbers as decimals (``0.296``, ``3e7``).  They become exact
rationals from their *decimal text*: ``"0.296"`` is 37/125, never the binary
double nearest to it.  A Python ``float`` is read through its shortest
round-trip decimal text (``repr``), which is the text a user typed for every
literal with at most 15 significant digits.
"""

from fractions import Fraction
from numbers import Integral, Rational

from sympy import QQ

from .errors import InvalidValueError

__all__ = ["as_rational"]


def as_rational(value, name="value", *, positive=False, nonzero=False):
    """Return ``value`` as an exact rational in SymPy's field QQ.

    Parameters
    ----------
    value : int, str, fractions.Fraction, float, sympy Rational or QQ element
        A decimal or fraction text (``"0.296"``, ``"3e7"``, ``"1/3"``) is read
        exactly; a float is read through ``repr``.
    name : str
        What the number is, for the error message.
    positive, nonzero : bool
        Require ``value > 0`` or ``value != 0``.

    Raises
    ------
    InvalidValueError
        For NaN, infinities, text that is not a number, or a violated sign.

    Examples
    --------
    >>> as_rational("0.296")
    37/125
    >>> as_rational(3e7)
    30000000
    >>> as_rational("-1/3")
    -1/3
    """
    q = _parse(value, name)
    if positive and q <= 0:
        raise InvalidValueError(f"{name} must be positive, got {value!r}")
    if nonzero and q == 0:
        raise InvalidValueError(f"{name} must be nonzero, got {value!r}")
    return q


def _parse(value, name):
    if isinstance(value, bool):
        raise InvalidValueError(f"{name} must be a number, got {value!r}")
    if type(value) is type(QQ(1)):
        return value
    if isinstance(value, Integral):
        return QQ(int(value))
    if isinstance(value, float):
        if value != value or value in (float("inf"), float("-inf")):
            raise InvalidValueError(f"{name} must be finite, got {value!r}")
        value = repr(value)
    if isinstance(value, Rational):
        return QQ(int(value.numerator), int(value.denominator))
    if isinstance(value, str):
        text = value.strip()
        try:
            fr = Fraction(text)
        except (ValueError, ZeroDivisionError):
            raise InvalidValueError(
                f"{name} must be a finite decimal or fraction, got {value!r}"
            ) from None
        return QQ(fr.numerator, fr.denominator)
    try:  # sympy.Rational, sympy.Integer, and other exact number types
        p, q = int(value.p), int(value.q)
    except (AttributeError, TypeError, ValueError):
        raise InvalidValueError(f"{name} must be an exact number, got {value!r}") from None
    return QQ(p, q)
