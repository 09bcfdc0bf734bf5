"""The coupled structure assembled, its characteristic polynomial det(K - lambda M) and its natural
frequencies (Eq. 35: the coupled structure resonates where det(I + R H) det(Z) det(Y_II) vanishes).
"""

from dataclasses import dataclass

import flint
import mpmath
from sympy import QQ, Poly, Symbol
from sympy.polys.matrices import DomainMatrix

from ...display import Result, cell, jsonable
from ...errors import NotSupportedError
from ...impedance import solve
from ...model import Structure
from ...roots import compare, isolate, refine, rounded
from .coupling import _designs

lam = Symbol("lambda")
"""lambda = w^2, the variable of the coupled characteristic polynomial."""


# -- the assembled coupled structure and its natural frequencies ------------------

def assemble_coupled(structure, appendants):
    """The host and its appendants assembled into one :class:`Structure`.

    Host DOF keep their numbers 1..N; the interior DOF of each appendant follow,
    appendant by appendant, in interior order (the order of
    :meth:`CoupledResponse.full`).  The load stays on the host.  This is the
    direct route that Method 2 avoids; it is what the tests check Method 2/3
    against, and what :func:`natural_frequencies` uses.

    Examples
    --------
    >>> from antires_sym.methods.appendant import absorber
    >>> from antires_sym.models import helicopter
    >>> S = assemble_coupled(helicopter(), [absorber(33, 10, 1)])
    >>> S.N, S.labels[-1]
    (45, 'absorber on DOF 33: absorber mass w')
    """
    from ... import _args

    _args.structure(structure)
    designs = _designs(appendants)
    N = structure.N
    for a in designs:
        for h in a.host_dofs:
            structure.dof_index(h)
    total = N + sum(len(a.interior) for a in designs)
    maps, off = [], N
    for a in designs:
        gl = {}
        for loc, h in a.boundary:
            gl[loc] = h - 1
        for loc in a.interior:
            gl[loc] = off
            off += 1
        maps.append([gl[k] for k in range(1, a.n + 1)])

    def grow(A, pick):
        rows = [[QQ(0)] * total for _ in range(total)]
        if A is not None:
            for i, row in enumerate(A.to_list()):
                rows[i][:N] = row
        for a, m in zip(designs, maps):
            Aa = pick(a)
            if Aa is None:
                continue
            loc = Aa.to_list()
            for r, i in enumerate(m):
                for c, j in enumerate(m):
                    rows[i][j] += loc[r][c]
        return DomainMatrix(rows, (total, total), QQ)

    damped = structure.C is not None or any(a.C is not None for a in designs)
    names = [a.name for a in designs]  # two appendants of one name (two equal absorbers): numbered apart
    names = [f"{n} #{names[:i].count(n) + 1}" if names.count(n) > 1 else n for i, n in enumerate(names)]
    labels = tuple(structure.labels) + tuple(
        f"{name}: {a.labels[k - 1]}" for a, name in zip(designs, names, strict=True) for k in a.interior)
    f = structure.f.to_list() + [[QQ(0)] for _ in range(total - N)]
    return Structure(
        M=grow(structure.M, lambda a: a.M), K=grow(structure.K, lambda a: a.K),
        f=DomainMatrix(f, (total, 1), QQ),
        C=grow(structure.C, lambda a: a.C) if damped else None,
        labels=labels, elements=structure.elements,
        name=f"{structure.name} + {', '.join(a.name for a in designs)}", units=structure.units)


def characteristic_polynomial(structure, appendants=()):
    """P(lambda), lambda = w^2, with det(K - lambda M) = c P(lambda), c != 0, exact.

    For the coupled structure (host plus ``appendants``; the host alone when
    none is given).  DOF without mass (zero rows of M: rotations of a lumped
    or no-rotary beam, a spring end) are condensed statically first, which is
    exact: det(K - lambda M) = det(K_bb) det(K_c - lambda M_aa).  P is the
    characteristic polynomial of M_aa^-1 K_c (monic).  Undamped only.

    Examples
    --------
    >>> from antires_sym.methods.appendant import absorber
    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> host = Structure(M=DomainMatrix([[QQ(1)]], (1, 1), QQ), K=DomainMatrix([[QQ(5)]], (1, 1), QQ),
    ...                  f=DomainMatrix([[QQ(1)]], (1, 1), QQ))
    >>> characteristic_polynomial(host, [absorber(1, 2, "0.5")]).as_expr()
    lambda**2 - 11*lambda + 20
    """
    from ... import _args

    _args.structure(structure)
    s = assemble_coupled(structure, appendants) if appendants else structure
    if s.damped:
        raise NotSupportedError("coupled natural frequencies of a damped structure (a quadratic eigenproblem)")
    Ml = s.M.to_list()
    massless = [i for i, row in enumerate(Ml) if all(v == 0 for v in row)]
    keep = [i for i in range(s.N) if i not in set(massless)]
    Kaa = s.K.extract(keep, keep)
    if massless:
        Kbb = s.K.extract(massless, massless)
        Kab = s.K.extract(keep, massless)
        X = solve(Kbb, Kab.transpose(), what=f"the stiffness of the massless DOF of {s.name}")
        Kaa = Kaa - Kab * X
    Maa = s.M.extract(keep, keep)
    Minv_K = solve(Maa, Kaa, what=f"the mass matrix of {s.name}")
    c = Minv_K.charpoly()  # descending
    return Poly.from_list([QQ(v) for v in c], lam, domain=QQ)


@dataclass(frozen=True, repr=False)
class NaturalFrequency(Result):
    """One natural frequency: lambda = w^2 certified, w in rad/s and Hz to dps digits."""

    lam: object
    omega: object
    hz: object
    multiplicity: int
    omega_enclosure: object = None
    """An Arb ball that contains the true w = sqrt(lambda), rad/s (from lambda's ball)."""
    hz_enclosure: object = None
    """An Arb ball that contains w / (2 pi), Hz."""

    @property
    def rigid(self):
        """True for a rigid-body mode (lambda = 0 exactly)."""
        return self.lam.exact is not None and self.lam.exact == 0

    def _summary(self):
        mult = f" x{self.multiplicity}" if self.multiplicity > 1 else ""
        return f"{cell(self.omega)} rad/s ({cell(self.hz)} Hz){mult}"

    def _row(self):
        return {"w (rad/s)": self.omega, "Hz": self.hz, "multiplicity": self.multiplicity, "rigid": self.rigid}

    def to_dict(self):
        return jsonable(self._row())


def natural_frequencies(structure, appendants=(), dps=30):
    """Natural frequencies of the coupled structure, ascending (Eq. 35).

    The real nonnegative roots lambda of :func:`characteristic_polynomial`,
    certified, and w = sqrt(lambda) (rad/s), w / (2 pi) (Hz) at ``dps`` digits.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> [mpmath.nstr(nf.omega, 6) for nf in natural_frequencies(helicopter(), dps=10)[:3]]
    ['0.0', '25.3195', '30.0']
    """
    from ... import _args

    dps = _args.dps(dps)
    P = characteristic_polynomial(structure, appendants)
    out = []
    for r in isolate(P, dps):
        if not r.is_real or compare(r, 0) < 0:  # decided exactly
            continue  # not expected for symmetric M > 0, K >= 0; kept out of the list
        with flint.ctx.workprec(int(dps * 3.33) + 64):
            om_ball = r.enclosure.real.nonnegative_part().sqrt()
            hz_ball = om_ball / (2 * flint.arb.pi())

        def omega_at(d, r=r):
            if r.exact is not None:  # at the working precision, not the dps of r's ball
                return flint.arb(flint.fmpq(int(r.exact.numerator), int(r.exact.denominator))).sqrt()
            return (r if d <= r.dps else refine(r, d)).enclosure.real.nonnegative_part().sqrt()

        # correctly rounded to dps digits from refined balls (sqrt of the dps-digit lambda is rounded twice)
        om_text = rounded(omega_at, dps)
        hz_text = rounded(lambda d: omega_at(d) / (2 * flint.arb.pi()), dps)
        with mpmath.workdps(dps + 10):
            om, hz = mpmath.mpf(om_text), mpmath.mpf(hz_text)
        out.append(NaturalFrequency(r, om, hz, r.multiplicity, om_ball, hz_ball))
    return tuple(out)
