"""Method 1's response pieces shared by every engine: the Symbol alpha, lazy numerators, the float response.

They sit here, with the response types, because every engine of Method 1 (:mod:`antires_sym.engines`) returns
them; :mod:`antires_sym.methods.modification` re-exports them (one direction: methods on top of engines).
"""

from collections.abc import Sequence
from dataclasses import dataclass

from sympy import Symbol

from ..display import Result, jsonable
from .points import _exact_near_poles, as_points, ratio_rows

__all__ = ["Numerators", "FloatResponse", "alpha"]

alpha = Symbol("alpha")
"""Method 1's parameter (paper Eq. 7): the modified elements' property is scaled by (1 + alpha).

It is defined here, with the response types, because every exact engine of Method 1
(:mod:`antires_sym.engines`) returns a :class:`RationalResponse` in it;
``antires_sym.methods.modification.alpha`` is the same Symbol."""



class Numerators(Sequence):
    """The numerators g_1..g_N, each built on first access and then kept.

    A large model asks for a few DOF; building all N numerators (each a row of
    R[:, m] C U with big rationals) would cost N times as much.  Behaves as a
    tuple: indexing (0-based, like ``g[k - 1]`` for DOF k), iteration, ``==``.
    ``build_many(indices) -> {index: numerator}``, when given, builds the
    missing ones of a slice or an iteration together (the multimodular engine
    does all of them in one run).
    """

    def __init__(self, N, build, build_many=None):
        self._N, self._build, self._build_many, self._cache = N, build, build_many, {}

    def __len__(self):
        return self._N

    def mapped(self, f):
        """The same numerators with ``f`` applied to each as it is built (the lazy ``map``)."""
        build_many = None if self._build_many is None else \
            (lambda ks: {k: f(v) for k, v in self._build_many(ks).items()})
        out = Numerators(self._N, lambda k: f(self._build(k)), build_many)
        out._cache.update({k: f(v) for k, v in self._cache.items()})
        return out

    def _fill(self, indices):
        missing = [i for i in indices if i not in self._cache]
        if self._build_many is not None and len(missing) > 1:
            self._cache.update(self._build_many(missing))

    def __iter__(self):
        self._fill(range(self._N))
        return (self[i] for i in range(self._N))

    def __getitem__(self, k):
        if isinstance(k, slice):
            idx = range(*k.indices(self._N))
            self._fill(idx)
            return tuple(self[i] for i in idx)
        if k < 0:
            k += self._N
        if not 0 <= k < self._N:
            raise IndexError(k)
        if k not in self._cache:
            self._cache[k] = self._build(k)
        return self._cache[k]

    def __eq__(self, other):
        if not isinstance(other, Sequence) or len(other) != self._N:
            return False
        return all(a == b for a, b in zip(self, other, strict=True))

    def __hash__(self):
        return hash(tuple(self))

    def __repr__(self):
        return f"Numerators({self._N} DOF, {len(self._cache)} built)"


@dataclass(frozen=True, repr=False)
class FloatResponse(Result):
    """Float counterpart of :class:`~antires_sym.response.RationalResponse`.

    ``Delta`` (ascending) and ``g`` (N x (deg + 1), ascending) as NumPy arrays.
    """

    Delta: object  # numpy.ndarray (NumPy is imported lazily)
    g: object
    lower: float = -1.0

    def _summary(self):
        return f"float x(alpha): {len(self.g)} DOF, degree {self.degree}"

    def _row(self):
        return {"N": len(self.g), "degree": self.degree, "lower": self.lower}

    def to_dict(self):
        """JSON-ready: ascending float coefficients of Delta and g."""
        return {"order": "ascending", "lower": jsonable(float(self.lower)),
                "Delta": jsonable([float(c) for c in self.Delta]),
                "g": [jsonable([float(c) for c in row]) for row in self.g]}

    @property
    def degree(self):
        return len(self.Delta) - 1

    def roots(self, dof):
        """numpy roots of g_dof (all of them, uncertified, unclassified)."""
        import numpy as np
        c = np.trim_zeros(self.g[dof - 1], "b")
        return np.polynomial.polynomial.polyroots(c) if len(c) > 1 else np.array([])

    def poles(self):
        import numpy as np
        return np.polynomial.polynomial.polyroots(self.Delta)

    def at(self, p):
        """The float response vector at one parameter value p (see :meth:`at_float` for many)."""
        import numpy as np
        powers = p ** np.arange(len(self.Delta))
        return (self.g @ powers) / (self.Delta @ powers)

    def at_float(self, points, dofs=None, *, bound=False):
        """g_k(p) / Delta(p) at many p: shape (len(dofs), len(points)), the package's convention.

        ``dofs`` are 1-based (default all).  The coefficients are already
        float, so this is Horner's rule on them (no cancellation is possible
        in float); ``bound=True`` adds the relative bound of
        :func:`~antires_sym.response.ratio_rows` for *these* coefficients (it
        does not include their own error).

        Examples
        --------
        >>> from antires_sym.models import helicopter
        >>> from antires_sym.methods.modification import Modification
        >>> fr = Modification((12, 19)).response_float(helicopter(), 60, reduce_rank=True)
        >>> fr.at_float([-0.5, 0.0, 0.5], dofs=[31]).shape
        (1, 3)
        """
        import numpy as np

        from .rational import _dof_index  # rational imports this module

        x = as_points(points)
        rows = np.arange(self.g.shape[0]) if dofs is None else \
            np.array([_dof_index(d, self.g.shape[0]) for d in dofs], dtype=np.int64)
        width = max(self.g.shape[1], len(self.Delta))
        A = np.zeros((len(rows) + 1, width), dtype=np.result_type(self.g, self.Delta))
        A[:-1, :self.g.shape[1]] = self.g[rows]
        A[-1, :len(self.Delta)] = self.Delta
        y, rel = ratio_rows(A, len(rows), np.full(len(rows), len(rows)), x, bound)
        # next to a root of Delta (a pole, or one that g_k shares: no cancellation in float) the quotient
        # of these coefficients is evaluated exactly: finite wherever it is, correctly rounded
        _exact_near_poles(list(A[:-1]), [A[-1]] * len(rows), [0] * len(rows), [A[-1]], x, y, rel)
        return (y, rel) if bound else y
