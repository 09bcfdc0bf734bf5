"""NumPy ``.npz`` models: arrays ``M``, ``K``, optional ``C``, ``f``, ``labels``, ``D_<n>``, or COO triplets.

The archive is read member by member with the ``.npy`` header checked first
(:func:`read_npz`): a file that is not a zip archive, a truncated or damaged
one, arrays of Python objects (never unpickled: that could run code) and
arrays whose declared size is above the size limit are named errors before
any data is read.
"""

import math
import os
import zipfile
import zlib

from ..errors import InputError, InvalidValueError, UnknownDOFError, WorkLimitError
from ._files import input_file
from .matrices import check_digits, d_number, from_matrices, megabytes_limit

__all__ = ["from_npz", "read_npz", "read_npy"]


def _header(fh, where, key, total, limit):
    """Check one .npy header (no objects, declared size within the limit); returns the new total bytes."""
    import numpy as np

    version = np.lib.format.read_magic(fh)
    header = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
    shape, _, dtype = header(fh)
    if dtype.hasobject:
        raise InputError(f"{where}: array {key!r} holds Python objects (dtype {dtype}); only numbers (and "
                         "strings for labels) are read: object arrays are never unpickled")
    total += math.prod(shape) * dtype.itemsize
    if total / 1e6 > limit:
        raise WorkLimitError(f"{where}: array {key!r} of shape {shape} ({dtype}) makes the arrays "
                             f"{total / 1e6:.0f} MB, above the limit of {limit} MB (--max-megabytes)")
    return total


_DAMAGED = (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError, NotImplementedError)


def read_npy(path, max_megabytes=None):
    """One ``.npy`` array, read safely (header checked first, never unpickled)."""
    import numpy as np

    path = input_file(path, "matrix file", max_megabytes=max_megabytes, missing=FileNotFoundError)
    limit = megabytes_limit(max_megabytes)
    try:
        with open(path, "rb") as fh:
            _header(fh, path, os.path.basename(path), 0, limit)
            fh.seek(0)
            return np.lib.format.read_array(fh, allow_pickle=False)
    except FileNotFoundError:
        raise
    except (InputError, WorkLimitError):
        raise
    except _DAMAGED as exc:
        raise InputError(f"{path} is not a valid .npy array (damaged, truncated or another format): {exc}") from None


def read_npz(path, max_megabytes=None):
    """The arrays of a ``.npz`` file as ``{name: ndarray}``, read safely (module docstring)."""
    import numpy as np

    path = input_file(path, "model file", max_megabytes=max_megabytes)
    try:
        with open(path, "rb") as fh:
            head = fh.read(4)
    except FileNotFoundError:
        raise InputError(f"model file {path} does not exist") from None
    except OSError as exc:
        raise InputError(f"cannot read {path}: {exc.strerror or exc}") from None
    if head[:2] != b"PK":
        raise InputError(f"{path} is not a NumPy .npz archive (an .npz is a zip file of .npy arrays, as written by "
                         f"numpy.savez; this file starts with {head!r})")
    limit = megabytes_limit(max_megabytes)
    arrays, total = {}, 0
    try:
        with zipfile.ZipFile(path) as zf:
            members, seen = [], set()
            for info in zf.infolist():
                name = info.filename
                if not name.endswith(".npy") or "/" in name:
                    raise InputError(f"{path}: member {name!r} is not a .npy array of the archive")
                if name in seen:  # zipfile would read the last one silently: which array is meant is not known
                    raise InputError(f"{path}: the archive holds two members named {name!r}; each array must "
                                     "appear once")
                seen.add(name)
                if info.flag_bits & 0x1:
                    raise InputError(f"{path}: member {name!r} is encrypted; the arrays of a model are read "
                                     "without a password (write the archive with numpy.savez)")
                members.append((name[:-4], info))
            for key, info in members:
                with zf.open(info) as fh:
                    total = _header(fh, path, key, total, limit)
            for key, info in members:
                with zf.open(info) as fh:
                    arrays[key] = np.lib.format.read_array(fh, allow_pickle=False)
    except (InputError, WorkLimitError):
        raise
    except _DAMAGED as exc:
        raise InputError(f"{path} is a damaged or truncated .npz archive: {exc}") from None
    return arrays


def from_npz(path, digits=None, *, load=None):
    """A structure from a NumPy ``.npz``: arrays M, K, optional C, f, labels, D_<n>.

    Sparse matrices can be stored as COO triplets ``K_row``, ``K_col``,
    ``K_data`` (0-based indices) with ``N`` (the number of DOF).
    """
    check_digits(digits)
    path = os.fspath(path)
    z = read_npz(path)
    files = set(z)
    arrays, used = {}, set()
    for key in ("M", "K", "C", "f"):
        if key in files:
            arrays[key] = z[key]
            used.add(key)
        elif {f"{key}_row", f"{key}_col", f"{key}_data"} <= files:
            if "N" not in files:
                raise InputError(f"{path}: COO triplets for {key} need the array N (the number of DOF)")
            N = _dof_count(z["N"], path)
            r, c, v = z[f"{key}_row"], z[f"{key}_col"], z[f"{key}_data"]
            if r.dtype.kind not in "iu" or c.dtype.kind not in "iu":
                raise InputError(f"{path}: {key}_row and {key}_col must be integer indices, got "
                                 f"{r.dtype} and {c.dtype}")
            if not (r.shape == c.shape == v.shape) or r.ndim != 1:
                raise InputError(f"{path}: {key}_row, {key}_col, {key}_data must be 1-D of one length")
            if r.size and (r.min() < 0 or c.min() < 0 or r.max() >= N or c.max() >= N):
                raise UnknownDOFError(f"{path}: {key} has an index outside 0..{N - 1} (N = {N})")
            shape = (N, 1) if key == "f" else (N, N)
            import scipy.sparse  # lazily: only COO triplets need it

            arrays[key] = scipy.sparse.coo_matrix((v, (r, c)), shape=shape)
            used |= {f"{key}_row", f"{key}_col", f"{key}_data", "N"}
    if "labels" in files and z["labels"].ndim != 1:
        raise InputError(f"{path}: labels must be a 1-D array of N strings, got shape {z['labels'].shape}")
    labels = [str(x) for x in z["labels"]] if "labels" in files else None
    used |= {"labels"} & files
    D = {d_number(k, path): z[k] for k in files if k.startswith("D_")}
    used |= {k for k in files if k.startswith("D_")}
    units = None
    if "units" in files:  # the model's unit system: a 0-d string array "SI", "US" or "none"
        from ..units import Units

        try:
            units = Units.of(str(z["units"].reshape(-1)[0]) if z["units"].size == 1 else z["units"])
        except InvalidValueError as exc:
            raise InvalidValueError(f"{path}: {exc}") from None
        used |= {"units"}
    unknown = sorted(files - used - {"N"})
    if unknown:
        raise InputError(f"{path}: unknown array(s) {', '.join(unknown)} "
                         "(expected M, K, C, f, labels, D_<n>, or COO triplets)")
    if "M" not in arrays or "K" not in arrays:
        raise InputError(f"{path}: the arrays M and K are required (found: {', '.join(sorted(files))})")
    s = from_matrices(arrays["M"], arrays["K"], arrays.get("f"), arrays.get("C"), D=D, labels=labels,
                      digits=digits, where=path, load=load,
                      name=os.path.splitext(os.path.basename(path))[0])
    if units is not None:
        from dataclasses import replace

        s = replace(s, units=units)
    return s


def _dof_count(a, path):
    """The array N of a COO archive: one positive integer."""
    if a.size != 1 or a.dtype.kind not in "iu" or int(a.reshape(-1)[0]) < 1:
        raise InputError(f"{path}: N must be one positive integer (the number of DOF), got {a!r}")
    return int(a.reshape(-1)[0])
