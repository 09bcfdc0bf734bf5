"""dp/dw of a search's designs, in Arb, from the batch's Gram matrix (no second solve per DOF).

:class:`_WDerivative` evaluates the implicit derivative of x_k(p, w) = 0 at
each realizable root of a candidate (:mod:`antires_sym.sensitivity` derives the
same ratio as N_w / (Delta g_k')).
"""

import flint
from sympy import QQ

from ..errors import PrecisionError
from ..methods.appendant import combine
from ..methods.modification import Modification, _rank_factor
from ..roots import _MAX_BITS
from ..roots.root import mid_text
from ..sensitivity import _dH


def _fq(c):
    """A QQ element as flint.fmpq (itself under SymPy's flint ground types)."""
    return c if type(c) is flint.fmpq else flint.fmpq(int(c.numerator), int(c.denominator))


def _flint_rep(A):
    """The flint.fmpq_mat of a DomainMatrix over QQ (SymPy's flint ground types), else None."""
    if not hasattr(A, "to_dfm_or_ddm") or A.domain != QQ:
        return None
    rep = A.to_dfm_or_ddm()
    rep = getattr(rep, "rep", None)
    return rep if isinstance(rep, flint.fmpq_mat) else None


def _arb_mat(A):
    """An exact DomainMatrix (or list of lists) over QQ as flint.arb_mat at the current precision.

    A DomainMatrix held by flint is converted in C (``arb_mat(fmpq_mat)``: each entry rounded as
    ``arb(fmpq)`` rounds it, the same balls).
    """
    rep = _flint_rep(A)
    if rep is not None:
        return flint.arb_mat(rep)
    rows = A.to_list() if hasattr(A, "to_list") else A
    return flint.arb_mat([[v if isinstance(v, flint.arb) else flint.arb(_fq(v)) for v in row] for row in rows])


class _WDerivative:
    """dp/dw at the realizable roots of every target DOF of one candidate, in Arb.

    Z(p) = Z + p E D E^T with D = D[m, m] (Method 1) or H_BB (Method 3), and
    dZ/dw = -2 w M + p E A1 E^T, A1 = dD/dw: 0 (stiffness), 2 D / w (mass,
    D = -w^2 M_D), dH_BB/dw (an appendant).  At a simple root p* of g_k, with
    x = Z(p*)^-1 f and h = Z(p*)^-1 e_k (Z symmetric),

        dp/dw = -(h^T (dZ/dw) x) / (h_m^T D x_m),

    the implicit derivative of x_k(p, w) = 0 (:mod:`~antires_sym.sensitivity`
    derives the same ratio as N_w / (Delta g_k')).  Through the host
    receptance, with D = C F and G = F R_mm C,

        x = R f - p R[:, m] C (I + p G)^-1 F x0_m,
        h = R e_k - p R[:, m] C (I + p G)^-1 F R_mk,

    so h^T M x needs only the batch's Gram matrix W = X^T M X and r x r
    solves.  Everything is evaluated in ball arithmetic on the root's
    enclosure, the precision raised until the result's relative radius is
    below 10^-dps: a certified enclosure, without the exact polynomial N_w.
    """

    def __init__(self, host, design, s, w, dofs):
        if isinstance(design, Modification):
            m, D = design.matrix(s, w)
            A1 = D * (2 / w) if design.property == "mass" else None
        else:
            a = design.appendant
            m, D = combine([a], w)
            A1 = _dH(a, w, a.M * (-2 * w))
        self.m, self.w, self.gram, self.dofs = list(m), w, host, list(dofs)
        self.design, self.structure = design, s
        n = len(m)
        F, piv = _rank_factor(D)
        self.exact = dict(C=D.extract(list(range(n)), list(piv)), F=F, D=D, A1=A1, Rmm=host.block(m, m),
                          x0m=host.block(m, [0]), RTm=host.block(m, self.dofs))
        self._at = {}
        self._shared = {}  # id(root) -> (root, (p, {k: ratio})): the first precision's ratios of a shared root

    def _numbers(self, prec):
        """The matrices as flint.arb_mat at ``prec`` bits, or as flint.fmpq_mat (exact) for prec None."""
        if prec not in self._at:
            conv = _fmpq_mat if prec is None else _arb_mat
            with flint.ctx.workprec(prec or 53):
                b = {name: None if A is None else conv(A) for name, A in self.exact.items()}
                W, wi = self.gram.W(prec), self.gram.index(self.m)
                b["G"] = b["F"] * b["Rmm"] * b["C"]
                b["Wmm"] = conv([[W[i][j] for j in wi] for i in wi])
                b["W0m"] = conv([[W[0][j] for j in wi]])
                b["WTm"] = conv([[W[i][j] for j in wi] for i in self.gram.index(self.dofs)])
                b["WT0"] = [W[i][0] for i in self.gram.index(self.dofs)]
                b["eye"] = conv([[int(i == j) for j in range(b["G"].nrows())] for i in range(b["G"].nrows())])
                b["-2w"] = -2 * _fq(self.w)
            self._at[prec] = b
        return self._at[prec]

    def _columns(self, prec, j):
        """What the ratio at DOF ``self.dofs[j]`` needs that does not depend on p (kept per precision)."""
        b = self._numbers(prec)
        cols = b.setdefault("columns", {})
        if j not in cols:
            X0 = _hstack(b["x0m"], b["RTm"], j)                    # [x0_m, R_mk]
            cols[j] = (X0, b["F"] * X0, _row(b["WTm"], j), b["WT0"][j])
        return b, cols[j]

    def _ratio(self, k, p, prec):
        """-(h^T Z_w x) / (h_m^T D x_m) at p: a ball (``prec`` bits) or exact (prec None, p rational).

        All in python-flint (arb_mat, or fmpq_mat exactly): one r x r solve with
        two right-hand sides, then the 2 x 2 products whose entries are the
        quadratic forms.
        """
        b, (X0, FX0, Wk, W0k) = self._columns(prec, self.dofs.index(k))
        CV = b["C"] * (b["eye"] + b["G"] * p).solve(FX0)         # C [v, v_k]
        # h^T M x = W_k0 - p W_km C v - p (C v_k)^T W_m0 + p^2 (C v_k)^T W_mm C v
        hMx = (W0k - p * (Wk * CV)[0, 0] - p * (b["W0m"] * CV)[0, 1]
               + p * p * (CV.transpose() * (b["Wmm"] * CV))[1, 0])
        Xm = X0 - b["Rmm"] * CV * p                                # [x_m, h_m]
        XmT = Xm.transpose()
        hZx = hMx * b["-2w"]
        if b["A1"] is not None:
            hZx += p * (XmT * b["A1"] * Xm)[1, 0]                  # h_m^T A1 x_m
        return -hZx / (XmT * b["D"] * Xm)[1, 0]                    # h_m^T D x_m

    def _ratio_many(self, ks, p, prec):
        """:meth:`_ratio` at one ball p for several DOF ``ks`` (the DOF whose g_k share the root): a list of balls.

        One r x r solve with the right-hand sides [F x0_m, F R_mk, ...] and one
        product per quadratic form, instead of one of each per DOF.  Every
        entry is the one :meth:`_ratio` computes, to the bit: Arb's solve and
        products give each column (each entry) from that column's inputs only
        (the LU of the same matrix; one dot product per entry), and the
        scalar steps are the same expressions (``tests/test_search.py``
        compares the two on every shared root of a search).
        """
        b = self._numbers(prec)
        cols = [self._columns(prec, self.dofs.index(k))[1] for k in ks]
        X0 = cols[0][0]
        n = X0.nrows()
        X0s = flint.arb_mat([[X0[i, 0]] + [c[0][i, 1] for c in cols] for i in range(n)])
        FX0 = cols[0][1]
        FX0s = flint.arb_mat([[FX0[i, 0]] + [c[1][i, 1] for c in cols] for i in range(FX0.nrows())])
        CV = b["C"] * (b["eye"] + b["G"] * p).solve(FX0s)        # C [v, v_k1, v_k2, ...]
        CV0 = flint.arb_mat([[CV[i, 0]] for i in range(n)])       # C v
        WkCv = flint.arb_mat([[c[2][0, j] for j in range(n)] for c in cols]) * CV0  # row i: W_ki,m C v
        W0mCV = b["W0m"] * CV
        CVWv = CV.transpose() * (b["Wmm"] * CV0)                  # row i + 1: (C v_ki)^T W_mm C v
        Xm = X0s - b["Rmm"] * CV * p                               # [x_m, h_m1, h_m2, ...]
        XmT, xm = Xm.transpose(), flint.arb_mat([[Xm[i, 0]] for i in range(n)])
        A1 = None if b["A1"] is None else XmT * b["A1"] * xm      # row i + 1: h_mi^T A1 x_m
        Dq = XmT * b["D"] * xm
        out = []
        for i, c in enumerate(cols):
            hMx = c[3] - p * WkCv[i, 0] - p * W0mCV[0, i + 1] + p * p * CVWv[i + 1, 0]
            hZx = hMx * b["-2w"]
            if A1 is not None:
                hZx += p * A1[i + 1, 0]
            out.append(-hZx / Dq[i + 1, 0])
        return out

    def at(self, k, cr, resp, dps, share=None):
        """dp/dw at the realizable root ``cr`` of g_k, certified to ``dps`` digits (text).

        ``share`` (the DOF of this candidate whose g_k have the root ``cr``
        too, ``k`` among them): the first precision's ratios of all of them
        from one solve (:meth:`_ratio_many`), kept for their own calls.
        """
        r = cr.root
        if r.multiplicity > 1:
            return "inf"
        if r.exact is not None:  # a rational root: the ratio exactly
            with flint.ctx.workprec(int(dps * 3.33) + 64):
                return _text(flint.arb(self._ratio(k, _fq(r.exact), None)), dps)
        work = dps + 10
        first = self._first(r, share, work) if share is not None and len(share) > 1 else None
        while work * 3.33 < _MAX_BITS:
            prec = int(work * 3.33) + 64
            with flint.ctx.workprec(prec):
                if first is not None:  # this precision's ball and ratio, computed with the root's other DOF
                    p, val = first[0], first[1][k]
                    first = None
                else:
                    p = _tighten(r, work)
                    val = None
                    if p is not None:
                        try:
                            val = self._ratio(k, p, prec)
                        except ZeroDivisionError:  # the ball too wide for the r x r solve: more precision
                            pass
                if val is not None and val.is_finite():
                    if val.rad() < abs(val).lower() * flint.arb(10) ** (-dps):
                        return _text(val, dps)
                    if val.contains(0):  # maybe exactly zero: the exact polynomial route decides
                        from ..sensitivity import sensitivity

                        (rs,) = sensitivity(self.structure, self.design, self.w, k, dps=dps, response=resp,
                                            roots=[cr])
                        return rs["w"].text
            work *= 2
        raise PrecisionError(f"could not certify dp/dw at the root {r.text} of DOF {k} to {dps} digits")

    def _first(self, r, share, work):
        """(p, {k: ratio or None}) at ``work`` digits for the DOF ``share`` of the root r, computed once."""
        entry = self._shared.get(id(r))
        if entry is None or entry[0] is not r:  # the root kept, so that its id is not reused
            with flint.ctx.workprec(int(work * 3.33) + 64):
                p = _tighten(r, work)
                vals = [None] * len(share)
                if p is not None:
                    try:
                        vals = self._ratio_many(share, p, int(work * 3.33) + 64)
                    except ZeroDivisionError:  # the ball too wide for the r x r solve: more precision
                        pass
            entry = self._shared[id(r)] = (r, (p, dict(zip(share, vals))))
        return entry[1]


def _text(ball, dps):
    """The decimal text of a certified ball's midpoint, as :mod:`~antires_sym.sensitivity` prints it."""
    return mid_text(ball, dps)  # nstr(mpf(mid)) at dps + 10 digits, without the mpf


def _tighten(root, digits):
    """An arb ball around the simple real root ``root`` of its irreducible factor, relative radius
    < 10^-digits, by interval Newton steps at the current precision (None if they stall).

    The enclosure isolates the root, q' has no zero on it, so every step
    N(X) = m - q(m) / q'(X) (m the midpoint) contains the root and X n N(X)
    is again an enclosure (the interval Newton theorem).
    """
    if not root.is_real:
        return None
    X = root.enclosure.real
    tol = flint.arb(10) ** (-digits)
    if X.rad() < abs(X).lower() * tol:  # the usual case: Arb's ball is already that tight
        return X
    q = flint.arb_poly([flint.arb(c) for c in root.factor.coeffs()])
    dq = q.derivative()
    for _ in range(64):
        if X.rad() < abs(X).lower() * tol:
            return X
        d = dq(X)
        if d.contains(0):
            return None
        m = flint.arb(X.mid())
        Y = (m - q(m) / d).intersection(X)
        if not Y.rad() < X.rad():
            return None
        X = Y
    return None


def _hstack(A, B, j):
    """[A | B[:, j]] (one column of A, one of B)."""
    return type(A)([[A[i, 0], B[i, j]] for i in range(A.nrows())])


def _row(A, i):
    return type(A)([[A[i, j] for j in range(A.ncols())]])


def _fmpq_mat(A):
    rep = _flint_rep(A)
    if rep is not None:
        return flint.fmpq_mat(rep)  # a copy (fmpq_mat is mutable)
    rows = A.to_list() if hasattr(A, "to_list") else A
    return flint.fmpq_mat([[v if isinstance(v, flint.fmpq) else _fq(v) for v in row] for row in rows])

