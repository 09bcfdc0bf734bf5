"""Exceptions of antires_sym.

Every error the package raises is an :class:`AntiresError`; each subclass names
the kind of culprit (a DOF, an element, a value, a singular matrix), and each
message names the culprit itself.  The CLI maps :class:`InputError` to exit
status 2 and :class:`NoSolutionError` to exit status 1.
"""

__all__ = [
    "AntiresError",
    "InputError",
    "InvalidValueError",
    "UnknownDOFError",
    "UnknownElementError",
    "ResonanceError",
    "NoSolutionError",
    "PrecisionError",
    "NotSupportedError",
    "WorkLimitError",
    "MissingDependencyError",
]


class AntiresError(Exception):
    """Base class of every error raised by antires_sym."""


class InputError(AntiresError, ValueError):
    """The input is malformed: the CLI exits with status 2."""


class InvalidValueError(InputError):
    """A number is not acceptable (NaN, infinite, non-positive length, ...)."""


class UnknownDOFError(InputError, LookupError):
    """A DOF number (1-based, as in the paper) is not a DOF of the structure."""


class UnknownElementError(InputError, LookupError):
    """An element number is not an element of the structure."""


class ResonanceError(InputError):
    """An impedance matrix is singular: the structure resonates at this frequency.

    Raised for Z(w) of the host, for the modified impedance at a pole alpha, and
    for an appendant whose interior or coupled impedance is singular.
    """


class NoSolutionError(AntiresError):
    """The design has no realizable root: the CLI exits with status 1."""


class PrecisionError(AntiresError):
    """The requested precision could not be certified."""


class NotSupportedError(InputError):
    """The combination of options is valid in principle but not implemented."""


class WorkLimitError(NotSupportedError):
    """An exact computation would exceed its configured size limit (the estimate names it)."""


class MissingDependencyError(NotSupportedError):
    """An optional library (an extra such as ``antires_sym[dask]``) is needed and not installed."""
