"""Checks of the public functions' arguments: a wrong type is a named error that names the argument.

Numbers go through :func:`antires_sym.rational.as_rational` (exact rationals,
NumPy scalars accepted); this module holds the other kinds of argument: a
structure, a whole number (DOF, element, size, dps; NumPy integers accepted),
a sequence, an object of a given type.  Every check raises an
:class:`~antires_sym.errors.InputError` (or its
:class:`~antires_sym.errors.InvalidValueError` for a number out of range)
whose message names the argument and what was given, instead of an
AttributeError or TypeError from deep inside.
"""

from numbers import Integral

from .errors import InputError, InvalidValueError

__all__ = ["dof", "dps", "integer", "instance", "sequence", "structure"]


def _given(value):
    text = repr(value)
    if len(text) > 60:
        text = f"{text[:40]}...{text[-10:]}"
    return f"{text} (a {type(value).__name__})"


def integer(value, name, *, lo=None, hi=None):
    """``value`` as a Python int: an int or a NumPy integer, not a bool, within lo..hi.

    >>> import numpy as np
    >>> integer(np.int64(31), "dof", lo=1)
    31
    >>> integer(2.5, "dof")
    Traceback (most recent call last):
    ...
    antires_sym.errors.InputError: dof must be a whole number, got 2.5 (a float)
    """
    if isinstance(value, bool) or not isinstance(value, Integral):
        if type(value).__module__ == "numpy" and getattr(value, "shape", None) == () and \
                hasattr(value, "dtype") and value.dtype.kind in "iu":
            return integer(value[()], name, lo=lo, hi=hi)  # a 0-d integer array
        raise InputError(f"{name} must be a whole number, got {_given(value)}")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        span = f"{lo if lo is not None else '-inf'}..{hi if hi is not None else 'inf'}"
        raise InvalidValueError(f"{name} must be in {span}, got {v}")
    return v


def dof(s, value, name="dof"):
    """A DOF of the structure ``s`` as its 1-based number: an int (NumPy integers too) or a label text.

    Raises UnknownDOFError (via :meth:`~antires_sym.model.Structure.dof_number`)
    for a number outside 1..N or an unknown label, InputError for another type.
    """
    if isinstance(value, str):
        return s.dof_number(value)
    return s.dof_index(integer(value, name)) + 1


def dps(value, name="dps", cap=None):
    """Significant digits: a whole number >= 1 (NumPy integers too), at most ``cap`` (default the
    bound of :func:`~antires_sym.roots.isolate`, MAX_DPS + GUARD_DPS: callers add guard digits)."""
    from .roots import GUARD_DPS, MAX_DPS

    cap = MAX_DPS + GUARD_DPS if cap is None else cap
    v = integer(value, name) if not isinstance(value, bool) else value
    if isinstance(v, bool) or not 1 <= v <= cap:
        raise InvalidValueError(f"{name} must be an integer 1..{cap}, got {value!r}")
    return v


_STRUCTURE = ("N", "dof_index", "labels", "name", "damped")
"""What the engines read of a structure besides its matrices: a Structure, or a view of one (the sweep's
restriction to some DOF, the sparse model) with the same attributes."""


def structure(value, name="structure"):
    """``value`` checked to be a :class:`~antires_sym.model.Structure` (or an object with its protocol)."""
    from .model import Structure

    if not isinstance(value, Structure) and not all(hasattr(value, a) for a in _STRUCTURE):
        raise InputError(f"{name} must be a Structure (antires_sym.Structure, e.g. antires_sym.helicopter() or "
                         f"antires_sym.load_structure(path)), got {_given(value)}")
    return value


def instance(value, types, name, what):
    """``value`` checked to be an instance of ``types``; ``what`` says what was expected."""
    if not isinstance(value, types):
        raise InputError(f"{name} must be {what}, got {_given(value)}")
    return value


def sequence(value, name, what="a sequence"):
    """``value`` as a tuple: a list, tuple or other iterable, not a str, bytes, dict or a number."""
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__iter__"):
        raise InputError(f"{name} must be {what} (a list or tuple), got {_given(value)}")
    return tuple(value)
