"""Spill-over guard: the natural frequencies of a modified structure nearest each target, certified.

A design that makes a DOF antiresonant at w can move a natural frequency of
the modified structure close to w: the antiresonance is then useless in
practice (the neighbouring DOF, or the same DOF at w +/- a few %, resonate).
For a design -- values of the parameters of Method 1 groups (alpha, the
property scaled by 1 + alpha) and of Method 3 appendants (beta, the appendant
scaled by beta) -- this module encloses the natural frequencies of the
modified structure, the undamped symmetric pencil

    K(p) - lambda M(p),   K(p) = K0 + sum_i p_i dK_i,   M(p) = M0 + sum_i p_i dM_i,

(lambda = w_n^2; a Method 1 stiffness group adds dK = D, a mass group
dM = D, an appendant dK = E K_A E^T and dM = E M_A E^T on the host DOF and
its own interior DOF), and reports for each target w the resonances on
either side and the margin 100 (w_n - w) / w in percent.

Certified route (:meth:`Guard.margins`)
---------------------------------------
With tau > 0 (the mean of the targets' lambda), A(p) = K(p) + tau M(p) is
positive definite for a physical design, and the pencil M x = theta A x
has theta = 1 / (lambda + tau): the modes near the targets have theta near
1 / (2 tau), and a mode without mass (a rotation of a lumped beam) has
theta = 0 instead of an infinite lambda.  A float generalized eigensolver
(LAPACK, through SciPy) gives theta' (ascending) and X with X^T A X ~ I,
X^T M X ~ diag(theta').  Then, in Arb ball arithmetic, with the parameter
values as balls (a certified root's enclosure),

    C = X^T A(p) X,   B = X^T M(p) X,   f >= ||C - I||_2,   g >= ||B - diag(theta')||_2

(Frobenius norms, enclosed).  If f < 1, C is positive definite, so X is
nonsingular and the pencil (B, C) has the eigenvalues of (M, A) (congruence).
Weyl's inequality puts the i-th eigenvalue of B within g of theta'_i, and
Ostrowski's theorem (Horn & Johnson, Thm. 4.5.9) the i-th eigenvalue of
C^-1/2 B C^-1/2 at c_i times it, c_i in [1/(1 + f), 1/(1 - f)]:

    theta_i in [1/(1 + f), 1/(1 - f)] * [theta'_i - g, theta'_i + g],

index by index, for every parameter value in the balls.  That encloses every
natural frequency with its mode number (no eigenvalue is missed or counted
twice), and the least margin over all modes is enclosed from them.  The
accuracy is relative, about 1e-11 on the helicopter whatever its 10^10 lb/ft
interface spring does to the rest of the spectrum.  When f >= 1 or a
decision (a band edge) is not reached, X is recomputed in mpmath at more
digits (Cholesky of A, then a symmetric eigensolver) and checked the same way.

With ``fast=True`` (what ``antires search`` uses for its thousands of
designs) f and g are first bounded without Arb: the products are done in
float64 and their rounding errors bounded a priori (Higham's gamma_N bounds,
the exact errors of the float64 parts; :func:`_float_residuals`).  These
bounds are looser (about N u |X|^T |A| |X|, 4e-10 on the helicopter), so the
Arb check is still run whenever the margins or the modes beside a target
would come out with a relative radius above 2^-23.

Float fast path (:meth:`Guard.float_margins`)
---------------------------------------------
The same eigensolver alone, in float64: uncertified, labelled so
(``Spillover.certified`` is False), a few times faster.

What the guard needs from a host: the model (``structure.M``, ``.K``, the
element table for Method 1 groups, the DOF for appendants).  A host known
only by measured receptances has no M and K, and the guard says so
(:class:`~antires_sym.errors.NotSupportedError`).

Examples
--------
>>> from antires_sym.models import helicopter
>>> from antires_sym.methods.modification import Modification, antiresonance
>>> s, mod = helicopter(), Modification((12, 19))
>>> design = antiresonance(s, mod, 31, w=60, dps=20).best()
>>> sp = margins(s, [mod], [design], [60])
>>> m = sp.margins[0]
>>> m.below.text, m.above.text                   # rad/s, the modes on either side of 60
('31.305', '65.0851')
>>> sp.certified, m.percent.str(6, radius=False)  # the nearest is 8.48 % away, enclosed
(True, '8.47511')
>>> margins(s, [mod], [design], [60], band=10).rejected
True
"""

import flint
import numpy as np

from ..errors import NotSupportedError
from .certified import _certified, _certified_many, _float, _float_many
from .pencil import Pencil, _excess
from .results import REJECTED, Margin, Resonance, Spillover

__all__ = ["Guard", "Pencil", "Resonance", "Margin", "Spillover", "margins", "float_margins", "REJECTED"]


class Guard:
    """The host's matrices, converted once, for the spill-over checks of many designs.

    Parameters
    ----------
    structure : Structure
        The host model (M and K are needed; a measured-receptance host without
        them raises NotSupportedError).

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.methods.modification import Modification
    >>> guard = Guard(helicopter())
    >>> sp = guard.margins([Modification((12, 19))], ["-0.76"], [60, 120])
    >>> [m.nearest.text for m in sp.margins]
    ['65.0971', '120.521']
    >>> guard.float_margins([Modification((12, 19))], [-0.76], [60]).margins[0].nearest.text
    '65.0971'
    """

    def __init__(self, structure):
        if getattr(structure, "M", None) is None or getattr(structure, "K", None) is None:
            raise NotSupportedError(
                "the spill-over guard needs the model's mass and stiffness matrices (M, K); a host known "
                "only by measured receptances has none")
        if structure.damped:
            raise NotSupportedError(f"{structure.name} is damped: natural frequencies of a damped structure "
                                    "(a quadratic eigenproblem) are not computed; the guard uses K and M")
        self.structure = structure
        self._lists = self._kernel = None
        self._float = self._float_errors = None

    def exact_lists(self):
        """(K, M) of the host as lists of QQ rows."""
        if self._lists is None:
            self._lists = (self.structure.K.to_list(), self.structure.M.to_list())
        return self._lists

    def kernel(self):
        """A basis of ker K of the host, exact (lists of ``flint.fmpq``, one per vector; from the rref of K).

        >>> from antires_sym.models import helicopter
        >>> len(Guard(helicopter()).kernel())  # its rigid-body modes
        2
        """
        if self._kernel is None:
            K = self.exact_lists()[0]
            n = len(K)
            R, rank = flint.fmpq_mat([[flint.fmpq(int(v.numerator), int(v.denominator)) for v in row]
                                      for row in K]).rref() if n else (None, 0)
            pivots, r = [], 0
            for j in range(n):
                if r < rank and R[r, j] != 0:
                    pivots.append(j)
                    r += 1
            free = [j for j in range(n) if j not in set(pivots)]
            basis = []
            for f in free:  # x_f = 1, the other free variables 0, each pivot variable from its row of R
                x = [flint.fmpq(0)] * n
                x[f] = flint.fmpq(1)
                for i, pj in enumerate(pivots):
                    x[pj] = -R[i, f]
                basis.append(x)
            self._kernel = basis
        return self._kernel

    def float_matrices(self):
        """(K, M) of the host in float64 (copies are made by the pencils)."""
        if self._float is None:
            self._float = tuple(np.array([[float(v) for v in row] for row in A], dtype=float)
                                for A in self.exact_lists())
        return self._float

    def float_errors(self):
        """Entrywise upper bounds of |K - float(K)| and |M - float(M)| (see :meth:`Pencil.float_errors`)."""
        if self._float_errors is None:
            out = []
            for A, F in zip(self.exact_lists(), self.float_matrices()):
                E = np.zeros(F.shape)
                for i, row in enumerate(A):
                    for j, v in enumerate(row):
                        if v:
                            E[i, j] = _excess(v, F[i, j])
                out.append(E)
            self._float_errors = tuple(out)
        return self._float_errors

    def pencil(self, groups):
        """The :class:`Pencil` of the host with ``groups`` (Modification, Design or Appendant objects)."""
        return Pencil(self, groups)

    def margins(self, groups, values, targets, *, band=None, fast=False):
        """The certified spill-over check of one design.

        Parameters
        ----------
        groups : sequence
            The parameter groups: :class:`~antires_sym.methods.modification.Modification`
            (alpha), :class:`~antires_sym.methods.design.Design` or
            :class:`~antires_sym.methods.appendant.Appendant` (beta).
        values : sequence
            One value per group: a certified root (ClassifiedRoot/Root: its
            ball is used), an arb ball, a rational-like, an mpmath number or a
            float (exactly the binary number it is).
        targets : sequence of rational-like
            Target frequencies w, rad/s.
        band : rational-like, optional
            Percent; :attr:`Spillover.rejected` says whether a natural
            frequency lies within +/- band % of a target.
        fast : bool
            Bound the residuals of the eigenbasis from float64 products
            first (:func:`_float_residuals`), instead of Arb products: a few
            times faster and still certified, but the enclosures are only
            guaranteed tight (relative radius below 2^-23) for the margins and
            the modes on either side of each target; far from them (the
            highest modes) they may be wider than the Arb check's.  The Arb
            check is run when the float bounds are not tight.  The margins,
            which only the modes near the targets decide, are the same;
            ``antires search`` uses this.

        Returns
        -------
        Spillover

        Raises
        ------
        InvalidValueError
            A value that is not realizable (alpha <= -1, beta <= 0, not real).
        NotSupportedError
            A damped structure or appendant, or K + tau M not positive
            definite (a mode with neither mass nor stiffness).
        """
        pencil = groups if isinstance(groups, Pencil) else self.pencil(groups)
        return _certified(pencil, values, targets, band, fast)

    def float_margins(self, groups, values, targets, *, band=None):
        """The same check in float64 only: uncertified (``certified=False``), faster."""
        pencil = groups if isinstance(groups, Pencil) else self.pencil(groups)
        return _float(pencil, values, targets, band)

    def margins_many(self, groups, designs, targets, *, band=None, fast=False, modes=True):
        """:meth:`margins` of many designs of the same groups (one value per group each), in one go.

        The float eigenbases of all the designs come from one stacked
        eigensolve and, with ``fast``, their residual bounds from one stacked
        product; each design is then checked as :meth:`margins` checks it.
        A tuple of :class:`Spillover`, one per design, in order.  With
        ``fast`` and ``modes=False`` (``antires search``) the float-bounded
        check encloses in Arb only the modes that decide the margins (the
        others are proven farther from every target in float64; the same
        margins, to the bit), and a Spillover so checked has ``modes`` None.

        Examples
        --------
        >>> from antires_sym.models import helicopter
        >>> from antires_sym.methods.modification import Modification
        >>> guard = Guard(helicopter())
        >>> [sp.margins[0].nearest.text for sp in
        ...  guard.margins_many([Modification((12, 19))], [["-0.76"], ["-1/2"]], [60], fast=True)]
        ['65.0971', '72.684']
        """
        pencil = groups if isinstance(groups, Pencil) else self.pencil(groups)
        return tuple(_certified_many(pencil, designs, targets, band, fast, all_modes=modes))

    def float_margins_many(self, groups, designs, targets, *, band=None):
        """:meth:`float_margins` of many designs (one stacked eigensolve); a tuple of :class:`Spillover`."""
        pencil = groups if isinstance(groups, Pencil) else self.pencil(groups)
        return tuple(_float_many(pencil, designs, targets, band))


def margins(structure, groups, values, targets, *, band=None):
    """The certified spill-over check of one design; see :meth:`Guard.margins`.

    For many designs on one host make one :class:`Guard` and call its methods:
    the host's matrices are then converted once.
    """
    return Guard(structure).margins(groups, values, targets, band=band)


def float_margins(structure, groups, values, targets, *, band=None):
    """The float fast path of :func:`margins` (uncertified); see :meth:`Guard.float_margins`."""
    return Guard(structure).float_margins(groups, values, targets, band=band)
