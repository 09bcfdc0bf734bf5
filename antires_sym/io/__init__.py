"""User models from files: TOML beam descriptions, Matrix Market and NumPy matrices.

:func:`load_structure` reads

- a **TOML** description (``.toml``): beam chains, springs, point masses,
  dampers and loads by DOF number, or a ``[matrices]`` table naming matrix
  files; every number stays exact (below);
- a **NumPy archive** (``.npz``): arrays ``M``, ``K``, optional ``C``, ``f``,
  ``labels`` and modification matrices ``D_<n>``;
- a **directory** of Matrix Market files ``M.mtx``, ``K.mtx``, optional
  ``C.mtx``, ``f.mtx`` and ``D_<n>.mtx`` (read with ``scipy.io.mmread``).

Exactness
---------
TOML numbers are read as *text* (``tomllib``'s ``parse_float`` hook hands over
the decimal string), so ``m0 = 0.296`` is exactly 37/125, as everywhere in
this package; integers are exact anyway, and a fraction can be written as a
string, ``EI1 = "1/3"``.

Matrix Market and NumPy files hold binary floats (``mmread`` parses the
decimal text of a ``.mtx`` into doubles).  Each double *is* a rational, and by
default (``digits=None``) it is converted exactly: 0.1 becomes
3602879701896397/36028797018963968, the value the file really holds.  With
``digits=d`` each double is first rounded to d significant decimal digits and
that decimal is read exactly: with ``digits=15``, 0.1 becomes 1/10.  The choice
changes the result: the exact conversion keeps the float model (the float
path and the exact path then describe the same matrices, and symmetry of a
symmetric float matrix is kept), but its denominators are powers of two of up
to ~1074 bits, which makes the exact polynomials' coefficients longer; rounding
recovers the decimal model a user typed (when it had at most d significant
digits) and keeps the numbers short, but a value that was computed in floating
point (not typed) is changed by up to half a unit in its d-th digit, which
moves the roots by about that relative amount times their condition.
Integer-valued files (Matrix Market ``integer`` field, integer arrays) are
exact either way.

Modifications name elements of the TOML element table (``antires alpha
--elements 3 4``) or, for matrix files, are given as matrices D directly:
``D_<n>`` (an N x N symmetric matrix) becomes element ``n`` of the element
table with base stiffness *and* base mass D on the DOF it touches; Method 1
then scales K by alpha D (``property="stiffness"``) or M by alpha D
(``"mass"``).  A D element is a modification direction only: K and M are the
file's, not sums of the element table.  :func:`with_modification_matrix`
does the same for a D from any source.

One module per format (``toml``, ``npz``, ``mtx``), behind one front door,
:func:`load_structure`, that picks the reader from the path; the conversions
they share (floats to rationals, checks, :func:`from_matrices`) are in
``matrices``.

Errors (all :class:`~antires_sym.errors.InputError`, CLI exit status 2) name
the file and the culprit: a wrong shape, a non-square or asymmetric matrix
(with the first asymmetric entry), NaN or infinity (with its position), an
unknown DOF (with the table entry), an unknown key (a typo), a DOF that no
element, spring or mass touches.
"""

import os

from ..errors import InputError
from .matrices import check_digits, float_to_rational, from_matrices, to_domain, with_modification_matrix
from .mtx import from_matrix_market, mmread
from .npz import from_npz
from .toml import from_toml

__all__ = ["load_structure", "load_matrix", "from_toml", "from_npz", "from_matrix_market",
           "from_matrices", "with_modification_matrix", "float_to_rational"]


def load_matrix(path, digits=None, *, key="D"):
    """One exact matrix from ``.mtx``, ``.npy`` or ``.npz`` (array ``key``)."""
    import numpy as np
    check_digits(digits)
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    try:
        if ext == ".mtx":
            A = mmread(path)
        elif ext == ".npy":
            A = np.load(path, allow_pickle=False)
        elif ext == ".npz":
            with np.load(path, allow_pickle=False) as z:
                if key not in z.files:
                    raise InputError(f"{path} has no array {key!r} (arrays: {', '.join(z.files)})")
                A = z[key]
        else:
            raise InputError(f"{path}: a matrix file must be .mtx, .npy or .npz, got {ext or 'no extension'!r}")
    except FileNotFoundError:
        raise InputError(f"matrix file {path} does not exist") from None
    return to_domain(A, digits, path)


def load_structure(path, digits=None, *, load=None):
    """Load a user model: ``.toml``, ``.npz`` or a directory of ``.mtx`` files.

    Parameters
    ----------
    path : str or os.PathLike
    digits : int, optional
        Round binary floats (``.npz``, ``.mtx``, ``.npy``) to this many
        significant decimal digits before the exact conversion; ``None`` (the
        default) converts each float exactly.  TOML decimals are always exact.
    load : dict, optional
        ``{dof: value}`` point loads (1-based) for a model file without a load.

    Returns
    -------
    Structure
        Exact over QQ, with sparse matrices; its element table holds the TOML
        elements or the ``D_<n>`` modification matrices.

    Examples
    --------
    >>> import pathlib
    >>> s = load_structure(pathlib.Path(__file__).parents[2] / "examples" / "cantilever.toml")
    >>> s.N, [e.number for e in s.elements][:3]
    (8, [1, 2, 3])
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        return from_matrix_market(path, digits, load=load)
    ext = os.path.splitext(path)[1].lower()
    if ext == ".toml":
        return from_toml(path, digits, load=load)
    if ext == ".npz":
        return from_npz(path, digits, load=load)
    if ext == ".mtx":
        raise InputError(f"{path}: a Matrix Market model is a directory of M.mtx, K.mtx (C.mtx, f.mtx), "
                         "or a TOML file with a [matrices] table; give that instead of one .mtx file")
    if not os.path.exists(path):
        raise InputError(f"model file {path} does not exist")
    raise InputError(f"{path}: unknown model format {ext or '(no extension)'!r}; use .toml, .npz or a directory "
                     "of .mtx files")
