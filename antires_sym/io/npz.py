"""NumPy ``.npz`` models: arrays ``M``, ``K``, optional ``C``, ``f``, ``labels``, ``D_<n>``, or COO triplets."""

import os

from ..errors import InputError, UnknownDOFError
from .matrices import check_digits, d_number, from_matrices

__all__ = ["from_npz"]


def from_npz(path, digits=None, *, load=None):
    """A structure from a NumPy ``.npz``: arrays M, K, optional C, f, labels, D_<n>.

    Sparse matrices can be stored as COO triplets ``K_row``, ``K_col``,
    ``K_data`` (0-based indices) with ``N`` (the number of DOF).
    """
    import numpy as np
    check_digits(digits)
    path = os.fspath(path)
    try:
        z = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise InputError(f"model file {path} does not exist") from None
    except (ValueError, OSError) as exc:
        raise InputError(f"{path} is not a NumPy .npz archive: {exc}") from None
    with z:
        files = set(z.files)
        arrays, used = {}, set()
        for key in ("M", "K", "C", "f"):
            if key in files:
                arrays[key] = z[key]
                used.add(key)
            elif {f"{key}_row", f"{key}_col", f"{key}_data"} <= files:
                if "N" not in files:
                    raise InputError(f"{path}: COO triplets for {key} need the array N (the number of DOF)")
                N = int(z["N"])
                r, c, v = z[f"{key}_row"], z[f"{key}_col"], z[f"{key}_data"]
                if not (r.shape == c.shape == v.shape) or r.ndim != 1:
                    raise InputError(f"{path}: {key}_row, {key}_col, {key}_data must be 1-D of one length")
                if r.size and (r.min() < 0 or c.min() < 0 or r.max() >= N or c.max() >= N):
                    raise UnknownDOFError(f"{path}: {key} has an index outside 0..{N - 1} (N = {N})")
                shape = (N, 1) if key == "f" else (N, N)
                import scipy.sparse  # lazily: only COO triplets need it

                arrays[key] = scipy.sparse.coo_matrix((v, (r, c)), shape=shape)
                used |= {f"{key}_row", f"{key}_col", f"{key}_data", "N"}
        labels = [str(x) for x in z["labels"]] if "labels" in files else None
        used |= {"labels"} & files
        D = {d_number(k, path): z[k] for k in files if k.startswith("D_")}
        used |= {k for k in files if k.startswith("D_")}
        unknown = sorted(files - used - {"N"})
        if unknown:
            raise InputError(f"{path}: unknown array(s) {', '.join(unknown)} "
                             "(expected M, K, C, f, labels, D_<n>, or COO triplets)")
        if "M" not in arrays or "K" not in arrays:
            raise InputError(f"{path}: the arrays M and K are required (found: {', '.join(sorted(files))})")
        return from_matrices(arrays["M"], arrays["K"], arrays.get("f"), arrays.get("C"), D=D, labels=labels,
                             digits=digits, where=path, load=load,
                             name=os.path.splitext(os.path.basename(path))[0])
