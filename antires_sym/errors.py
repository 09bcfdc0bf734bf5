"""Exceptions of antires_sym.

Every error the package raises is an :class:`AntiresError`; each subclass names
the kind of culprit (a DOF, an element, a value, a singular matrix), and each
message names the culprit itself.  Each class carries the CLI's exit status
(``exit_status``): 2 for :class:`InputError` (bad input) and for every other
expected failure, 1 for :class:`NoSolutionError` (the input is fine, the
design has no realizable solution).  Anything else that escapes the CLI is an
internal error (exit status 3, "please report").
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
    "OutputError",
    "UsageError",
    "FileFormatError",
    "MissingDataError",
    "UnitError",
    "FrequencyLineError",
    "WorkerLostError",
]


class AntiresError(Exception):
    """Base class of every error raised by antires_sym."""

    #: The ``antires`` exit status of this kind of failure.
    exit_status = 2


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

    exit_status = 1


class PrecisionError(AntiresError):
    """The requested precision could not be certified."""


class NotSupportedError(InputError):
    """The combination of options is valid in principle but not implemented."""


class WorkLimitError(NotSupportedError):
    """An exact computation would exceed its configured size limit (the estimate names it)."""


class MissingDependencyError(NotSupportedError):
    """An optional library (an extra such as ``antires_sym[dask]``) is needed and not installed."""


class OutputError(InputError):
    """An output path cannot be written (a directory, a missing or read-only folder, a bad extension)."""


class UsageError(InputError):
    """The command line itself is malformed (argparse's usage errors)."""


class FileFormatError(InputError):
    """A file is not what its format says: a corrupt record, a wrong dataset or card type."""


class MissingDataError(InputError, LookupError):
    """Data a computation needs are not in the file: measured entries R[i, j], a reference, a matrix.

    The message lists every missing item, not only the first.
    """


class UnitError(InputError):
    """A quantity's kind or unit is unclear or inconsistent (a function type that is not a
    receptance, mobility or accelerance; displacement in one file and velocity in the next)."""


class FrequencyLineError(InputError):
    """The excitation frequency is not one of the measured frequency lines (within the tolerance)."""


class WorkerLostError(AntiresError):
    """A local worker process ended before its batch was finished (killed, or out of memory).

    The batches finished before it were handed back (and kept by ``--out``); the run
    stops rather than wait for a result that will not come.
    """
