"""Boxes proven to hold exactly one solution of a polynomial system: the Krawczyk test in Arb.

For F : R^p -> R^p (or C^p) polynomial, a box X with center c, any matrix Y
(an approximate inverse of the Jacobian J(c)), the Krawczyk operator

    K(X) = c - Y F(c) + (I - Y J(X)) (X - c)

(J(X) enclosing the Jacobian over the whole box) satisfies: if K(X) lies in
the interior of X, then X contains exactly one zero of F, and it lies in K(X)
(Krawczyk 1969; Moore's form of the theorem, as in Rump's verification
methods).  Everything here is python-flint ball arithmetic (``arb``, ``acb``,
``arb_mat``, ``acb_mat``), so the enclosures are rigorous.  Complex boxes are
products of rectangles (``acb``: a real and an imaginary ball).

Examples
--------
>>> import flint
>>> ctx = flint.fmpq_mpoly_ctx.get(("x", "y"), "lex")
>>> x, y = ctx.gens()
>>> sys = System([x**2 + y**2 - 2, x - y])
>>> box = sys.krawczyk([flint.arb("1.0001"), flint.arb("0.9999")], "1e-3", prec=80)
>>> box is not None, box[0].contains(1), box[1].contains(1)
(True, True, True)
>>> sys.krawczyk([flint.arb(3), flint.arb(3)], "1e-3", prec=80) is None   # no solution there
True
"""

import flint

__all__ = ["System"]


class System:
    """F = (f_1..f_p) and its Jacobian, evaluated in ball arithmetic.

    Parameters
    ----------
    polys : sequence of fmpq_mpoly
        p polynomials in p variables (one context).
    """

    def __init__(self, polys):
        self.polys = tuple(polys)
        if not self.polys:
            raise ValueError("an empty system")
        ctx = self.polys[0].context()
        self.p = ctx.nvars()
        self.jacobian = tuple(tuple(f.derivative(i) for i in range(self.p)) for f in self.polys)
        self._terms = {}

    def _compiled(self, f, prec):
        key = (id(f), prec)
        if key not in self._terms:
            with flint.ctx.workprec(prec):
                self._terms[key] = (f, [(tuple(e), flint.arb(c)) for e, c in zip(f.monoms(), f.coeffs())])
        return self._terms[key][1]

    def _eval(self, f, xs, prec, powers):
        acc = None
        for e, c in self._compiled(f, prec):
            term = c
            for i, k in enumerate(e):
                if k:
                    term = term * powers[i][k]
            acc = term if acc is None else acc + term
        return acc if acc is not None else xs[0] * 0

    @staticmethod
    def _powers(xs, degrees):
        out = []
        for x, d in zip(xs, degrees):
            pw = [x ** 0 if hasattr(x, "__pow__") else 1, x]
            for _ in range(2, d + 1):
                pw.append(pw[-1] * x)
            out.append(pw)
        return out

    def _degrees(self):
        d = [0] * self.p
        for f in self.polys:
            for i, v in enumerate(f.degrees()):
                d[i] = max(d[i], int(v))
        return d

    def values(self, xs, prec):
        """F(xs) (arb or acb entries) at ``prec`` bits."""
        with flint.ctx.workprec(prec):
            pw = self._powers(xs, self._degrees())
            return [self._eval(f, xs, prec, pw) for f in self.polys]

    def jac(self, xs, prec):
        """J(xs) as a list of rows."""
        with flint.ctx.workprec(prec):
            pw = self._powers(xs, self._degrees())
            return [[self._eval(g, xs, prec, pw) for g in row] for row in self.jacobian]

    def krawczyk(self, center, radius, prec=128):
        """The box center +/- radius if Krawczyk proves it holds exactly one zero of F, else None.

        ``center`` is a list of arb (real box) or acb (complex box) midpoints
        (their radii are ignored); ``radius`` an arb-like number or a list of
        them (per coordinate; for acb, on both the real and imaginary parts).
        Returns the list of enclosures K(X) (inside the box; the zero lies
        in them).
        """
        cplx = any(isinstance(c, flint.acb) for c in center)
        with flint.ctx.workprec(prec):
            T = flint.acb if cplx else flint.arb
            c = [T(x).mid() for x in center]
            rad = radius if isinstance(radius, (list, tuple)) else [radius] * self.p
            rad = [flint.arb(r).abs_upper() for r in rad]
            if cplx:
                X = [flint.acb(flint.arb(ci.real, r), flint.arb(ci.imag, r)) for ci, r in zip(c, rad)]
            else:
                X = [flint.arb(ci, r) for ci, r in zip(c, rad)]
            Fc = self.values(c, prec)
            JX = self.jac(X, prec)
            Jc = self.jac(c, prec)
            Mat = flint.acb_mat if cplx else flint.arb_mat
            try:
                Y = Mat([[v.mid() for v in row] for row in Jc]).inv().mid()
            except (ZeroDivisionError, ValueError):
                return None
            Ym = Y
            n = self.p
            I = Mat([[1 if i == j else 0 for j in range(n)] for i in range(n)])
            A = I - Ym * Mat(JX)
            d = Mat([[X[i] - c[i]] for i in range(n)])
            f = Mat([[v] for v in Fc])
            K = Mat([[ci] for ci in c]) - Ym * f + A * d
            out = [K[i, 0] for i in range(n)]
            for Ki, Xi in zip(out, X):
                if cplx:
                    if not (Xi.real.contains_interior(Ki.real) and Xi.imag.contains_interior(Ki.imag)):
                        return None
                elif not Xi.contains_interior(Ki):
                    return None
            return out

    def excludes(self, box, prec=128):
        """True when some f_j is certainly nonzero on the box (no zero of F in it)."""
        for v in self.values(list(box), prec):
            if not v.contains(0):
                return True
        return False
