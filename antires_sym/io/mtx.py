"""Matrix Market models: a directory of ``M.mtx``, ``K.mtx``, optional ``C.mtx``, ``f.mtx``, ``D_<n>.mtx``.

A comment line ``% units: SI`` (or ``US``, ``none``) in ``M.mtx``'s header names the model's unit system.
"""

import os

from ..errors import InputError
from ._files import input_file
from .matrices import check_digits, d_number, from_matrices, megabytes_limit

__all__ = ["from_matrix_market"]


def mmread(path, max_megabytes=None):
    """``scipy.io.mmread`` with the header checked first: the declared entries within the size limit."""
    import scipy.io  # lazily: `import antires_sym` does not load SciPy

    from ..errors import WorkLimitError

    path = input_file(path, "matrix file", max_megabytes=max_megabytes, missing=FileNotFoundError)
    limit = megabytes_limit(max_megabytes)
    try:
        rows, cols, entries, fmt, field, _ = scipy.io.mminfo(path)
        stored = rows * cols if fmt == "array" else entries
        if field in ("pattern",) or field not in ("real", "integer", "complex"):
            raise InputError(f"{path}: Matrix Market field {field!r}; M, K, C, f and D must be real numbers")
        if stored * 24 / 1e6 > limit:  # index, index, value
            raise WorkLimitError(f"{path}: declares {rows} x {cols} with {stored} stored entries, above the "
                                 f"limit of {limit} MB (--max-megabytes)")
        return scipy.io.mmread(path)
    except FileNotFoundError:
        raise
    except (InputError, WorkLimitError):
        raise
    except (ValueError, OSError, IndexError, OverflowError, TypeError) as exc:
        raise InputError(f"{path} is not a valid Matrix Market file: {exc}") from None


def from_matrix_market(directory, digits=None, *, load=None):
    """A structure from a directory holding M.mtx, K.mtx, optional C.mtx, f.mtx, D_<n>.mtx."""
    check_digits(digits)
    directory = os.fspath(directory)
    found = {}
    for name in sorted(os.listdir(directory)):
        stem, ext = os.path.splitext(name)
        if ext.lower() == ".mtx":
            found[stem] = os.path.join(directory, name)
    missing = [k for k in ("M", "K") if k not in found]
    if missing:
        raise InputError(f"{directory}: no {' or '.join(k + '.mtx' for k in missing)} "
                         f"(Matrix Market files found: {', '.join(sorted(found)) or 'none'})")
    def read(p):
        try:
            return mmread(p)
        except FileNotFoundError:  # a dangling symbolic link
            raise InputError(f"{directory}: {os.path.basename(p)} is a link to a file that does not exist") from None

    arrays = {k: read(p) for k, p in found.items() if k in ("M", "K", "C", "f")}
    D = {d_number(k, directory): read(p) for k, p in found.items() if k.startswith("D_")}
    unknown = [k for k in found if k not in ("M", "K", "C", "f") and not k.startswith("D_")]
    if unknown:
        raise InputError(f"{directory}: unknown matrix file(s) {', '.join(u + '.mtx' for u in unknown)} "
                         "(expected M, K, C, f, D_<element number>)")
    s = from_matrices(arrays["M"], arrays["K"], arrays.get("f"), arrays.get("C"), D=D, digits=digits,
                      where=directory, name=os.path.basename(os.path.normpath(directory)), load=load)
    units = _units_comment(found["M"])
    if units is not None:
        from dataclasses import replace

        s = replace(s, units=units)
    return s


def _units_comment(path):
    """The unit system of a ``% units: SI`` (or ``US``, ``none``) comment line in a Matrix Market header."""
    import re

    from ..errors import InvalidValueError
    from ..units import Units

    with open(path, encoding="utf-8", errors="replace") as fh:
        for line in fh:
            if not line.startswith("%"):
                break  # the comments end where the size line begins
            m = re.match(r"%+\s*units\s*[:=]\s*\"?([^\"\s]+)\"?\s*$", line.strip(), re.IGNORECASE)
            if m:
                try:
                    return Units.of(m.group(1))
                except InvalidValueError as exc:
                    raise InvalidValueError(f"{path}: {exc}") from None
    return None
