"""Method 1: scale a property of chosen elements by (1 + alpha) (paper Eqs. 7-18).

(Z + alpha D) y0 = f0, D the assembled base matrices of the modified elements
(their elastic stiffness, or -w^2 times their mass).  With m the n DOF that D
touches, u = y0[m], w = (R f0)[m] and G = R[m, m] D[m, m] the paper reduces this
to (I + alpha G) u = w (Eq. 12) and inverts I + alpha G by Leverrier (Eq. 14).

D has rank r < n in general (a beam's stiffness has two rigid-body modes, so two
elements give r = 4 of n = 8), and so the polynomials have degree r, not n.
Here D[m, m] = C F is factored exactly (F: the r nonzero rows of its reduced
row echelon form, C: its r pivot columns), which turns Eq. 12 into the r x r
system (I + alpha F R[m,m] C) v = F w, v = F u, and

    y0(alpha) = R f0 - alpha R[:, m] C v(alpha),

with v from Faddeev-LeVerrier on the r x r matrix.  Every coordinate is then
g_k(alpha) / Delta(alpha), Delta(alpha) = det(I + alpha G), for all k at once.
"""

from dataclasses import dataclass, field

import mpmath
from sympy import QQ

from ..display import Result, html_table, jsonable, property_unit
from ..engines.leverrier import EXACT, FLOAT, resolvent
from ..engines.rank import rank_factor as _rank_factor
from ..errors import InputError, NoSolutionError, NotSupportedError, WorkLimitError
from ..impedance import Receptance, receptance_columns_float
from ..model import PROPERTIES
from ..rational import as_rational
from ..response import ComplexRationalResponse, FloatResponse, Numerators, RationalResponse, alpha
from ..roots import nearest, offset, poly_from_coeffs
from ..units import Units

__all__ = ["Modification", "FloatResponse", "alpha", "Antiresonance", "antiresonance", "ENGINES", "choose_engine",
           "engine_estimates", "engine_megabytes"]

ENGINES = ("auto", "dense", "banded", "multimodular")
"""The exact engines of Method 1 (:meth:`Modification.response`)."""


_EAGER_ROWS = 200
"""Models with at most this many DOF get all numerators' rows in one matrix product."""


@dataclass(frozen=True, repr=False)
class Modification(Result):
    """Scale ``property`` of ``elements`` together by (1 + alpha).

    Parameters
    ----------
    elements : tuple of int
        Element numbers of the structure's element table.
    property : {"stiffness", "mass"}
        EI (the elastic stiffness) or the mass per length.

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> r = Modification((12, 19)).response(helicopter(), w=60)
    >>> r.rank, r.formal_degree, r.degree
    (4, 8, 4)
    """

    elements: tuple
    property: str = "stiffness"

    def __post_init__(self):
        from .. import _args

        els = _args.sequence(self.elements, "Modification elements", "a sequence of element numbers")
        object.__setattr__(self, "elements", tuple(_args.integer(e, "Modification element") for e in els))
        if not els:
            raise InputError("Modification elements: give at least one element number")
        if not isinstance(self.property, str) or self.property not in PROPERTIES:
            raise InputError(f"unknown property {self.property!r}; choose one of {', '.join(PROPERTIES)}")

    def matrix(self, structure, w):
        """(m, D[m, m]): the touched DOF (1-based) and the impedance change per unit alpha."""
        m, D = structure.modification_matrix(self.elements, self.property)
        if self.property == "mass":
            w = as_rational(w, "excitation frequency w", positive=True)
            D = D * (-(w * w))
        return m, D

    def describe(self):
        els = ", ".join(str(e) for e in self.elements)
        return f"{self.property} of element{'s' if len(self.elements) > 1 else ''} {els} scaled by (1 + alpha)"

    def _summary(self):
        return self.describe()

    def _row(self):
        return {"elements": self.elements, "property": self.property}

    def to_dict(self):
        return {"elements": list(self.elements), "property": self.property}

    def response(self, structure, w, *, receptance=None, engine="auto", dofs=None):
        """The exact :class:`RationalResponse` x(alpha) of every DOF.

        For a damped structure (Z over QQ_I) the result is a
        :class:`~antires_sym.response.ComplexRationalResponse`: g_k and Delta
        have Gaussian-rational coefficients, kept as (real, imaginary) pairs of
        QQ polynomials; see :func:`antires_sym.methods.damped.minimize_amplitude`.

        ``receptance`` (a :class:`~antires_sym.impedance.Receptance` of the same
        structure and w) lets several modifications share the host's solves.
        A host with ``scaled_columns(m)`` -> ``(c, c R f, c R[:, m])`` (one
        common denominator c, as the sweep's pencil route keeps its entries)
        gives the same response from smaller numbers.

        ``engine`` (:data:`ENGINES`): ``"dense"`` or ``"banded"`` solve the
        host's receptance columns exactly with that solver
        (:func:`~antires_sym.impedance.solve`); ``"multimodular"`` finds Delta
        and the numerators of ``dofs`` modulo word-size primes without them
        (:mod:`~antires_sym.engines.multimodular`: large banded models, undamped);
        ``"auto"`` takes multimodular for an undamped narrow-band model of at
        least :data:`~antires_sym.engines.multimodular.MULTIMODULAR_MIN_N` DOF when no
        ``receptance`` is given, else the receptance with the solver
        :func:`~antires_sym.impedance.solve` picks.  Every engine gives the
        same response (==); ``response.engine`` says which one ran.
        ``dofs`` (1-based) are the DOF whose numerators the multimodular engine
        computes at once (default all; the others on first access, one run
        each); the receptance engines build any numerator on first access, those
        of ``dofs`` from one product of their rows (a search asks for its target DOF).
        """
        from .. import _args
        from ..engines import multimodular

        _args.structure(structure)
        if receptance is None:
            if engine in ("dense", "banded"):  # by name: checked here (auto's choice is within the memory limit)
                _check_named(structure, self, w, dofs, engine)
            engine = choose_engine(structure, w, engine, modification=self, dofs=dofs)
        elif engine not in ENGINES:
            raise InputError(f"unknown engine {engine!r}; choose one of {', '.join(ENGINES)}")
        if engine == "multimodular":
            return multimodular.response(structure, self, w, dofs=dofs)
        m, D = self.matrix(structure, w)
        Rc = receptance if receptance is not None else \
            Receptance(structure, w, method="auto" if engine == "auto" else engine)
        # A host that keeps its entries over one denominator (the sweep's pencil route) gives c R f and
        # c R[:, m] (``scaled_columns``): with G' = c G the resolvent has Delta'_j = c^j Delta_j and the
        # numerators g'_kj = c^(j+1) g_kj, so the same response comes from numbers without denominators.
        if not hasattr(Rc, "scaled_columns") and hasattr(Rc, "prepare"):
            Rc.prepare(m)  # R f and R[:, m] in one elimination (response() then columns(m) would be two)
        c, x0, Rm = Rc.scaled_columns(m) if hasattr(Rc, "scaled_columns") else (None, Rc.response(), Rc.columns(m))
        N, n = structure.N, len(m)
        idx = [d - 1 for d in m]
        F, pivots = _rank_factor(D)
        r = len(pivots)
        if r == 0:
            raise InputError(f"the modification ({self.describe()}) changes nothing: D = 0")
        K = Rc.Z.domain  # QQ, or QQ_I when the structure is damped
        C = D.extract(list(range(n)), list(pivots)).convert_to(K)
        F = F.convert_to(K)
        G = F * Rm.extract(idx, list(range(n))) * C
        wr = F * x0.extract(idx, [0])
        Delta, U = resolvent(G.to_field(), wr, EXACT)
        cpow = None if c is None else [c ** j for j in range(r + 2)]
        CU = C * U  # n x r; row k of R[:, m] C U gives -coefficients of alpha^(j+1)
        x0l = [row[0] for row in x0.to_list()]
        # A small model takes all rows (or the rows of ``dofs``, when given) in one product (in C with
        # flint); a large one builds a row when its DOF is asked for (the full product of big rationals
        # would cost N rows for the few DOF a user wants).
        P = None
        if N <= _EAGER_ROWS:
            ks = range(N) if dofs is None else sorted({structure.dof_index(d) for d in dofs})
            P = dict(zip(ks, (Rm * CU if len(ks) == N else Rm.extract(list(ks), list(range(n))) * CU).to_list()))
        Rrows, CUl = (None, None) if P is not None and len(P) == N else (Rm.to_list(), CU.to_list())

        def coeffs(k, Pk=None):  # numerator of DOF k+1: x0_k Delta(alpha) - alpha (R[k, m] C U)(alpha)
            if Pk is None:
                Pk = P[k] if P is not None and k in P else \
                    [sum((Rrows[k][i] * CUl[i][j] for i in range(n)), K.zero) for j in range(r)]
            out = [x0l[k] * Delta[0]] + [x0l[k] * Delta[j] - Pk[j - 1] for j in range(1, r + 1)]
            return out if cpow is None else [v / cpow[j + 1] for j, v in enumerate(out)]

        def build_many(ks):  # a slice or an iteration: their rows of R[:, m] C U in one product (flint)
            ks = list(ks)
            if P is not None and all(k in P for k in ks):
                return {k: _poly(coeffs(k, P[k])) for k in ks}
            rows = (Rm.extract(ks, list(range(n))) * CU).to_list()
            return {k: _poly(coeffs(k, rows[t])) for t, k in enumerate(ks)}

        fields = dict(lower=QQ(-1), rank=r, formal_degree=n, labels=structure.labels,
                      description=f"{self.describe()} on {structure.name}, w = {Rc.w} rad/s")
        Dl = Delta if cpow is None else [v / cpow[j] for j, v in enumerate(Delta)]  # (coeffs keeps Delta')
        if K == QQ:
            return RationalResponse(param=alpha, Delta=_poly(Dl),
                                    g=Numerators(N, lambda k: _poly(coeffs(k)), build_many),
                                    engine=getattr(Rc, "engine", ""), **fields)
        def pair(k):
            ck = coeffs(k)
            return _poly([c.x for c in ck]), _poly([c.y for c in ck])
        return ComplexRationalResponse(
            param=alpha, Delta=(_poly([c.x for c in Dl]), _poly([c.y for c in Dl])),
            g=Numerators(N, pair), **fields)

    def response_float(self, structure, w, *, reduce_rank=False, rtol=None):
        """Method 1 in float64: float receptance, float Leverrier on G (the fast path).

        By default G is the paper's n x n matrix R[m, m] D[m, m] (Eq. 12), so the
        float polynomials have the formal degree n; their extra coefficients are
        rounding noise, which gives spurious roots.  ``reduce_rank=True`` factors
        D by its numerical rank first (singular values above ``rtol`` times the
        largest, default n * eps).
        """
        import numpy as np

        from .. import _args

        _args.structure(structure)
        m, D = self.matrix(structure, w)
        Df = np.array(D.to_Matrix(), dtype=float)
        x0, Rm = receptance_columns_float(structure, w, m)
        idx = [d - 1 for d in m]
        if reduce_rank:
            Us, s, Vt = np.linalg.svd(Df)
            tol = (rtol if rtol is not None else len(m) * np.finfo(float).eps) * s[0]
            r = int(np.sum(s > tol))
            Cf, Ff = Us[:, :r] * s[:r], Vt[:r]
        else:
            Cf, Ff = Df, np.eye(len(m))
        G = Ff @ Rm[idx] @ Cf
        Delta, U = resolvent(G, Ff @ x0[idx], FLOAT)
        P = Rm @ Cf @ U
        g = np.empty((structure.N, len(Delta)), dtype=np.result_type(P, x0))
        g[:, 0] = x0 * Delta[0]
        for j in range(1, len(Delta)):
            g[:, j] = x0 * Delta[j] - P[:, j - 1]
        return FloatResponse(np.array(Delta), g, lower=-1.0)

    def designed_values(self, structure, alpha_value, dps=30):
        """The scaled property values of each element at ``alpha_value``.

        Returns a list of ``(element, name, base, designed)``: ``designed`` is
        ``base * (1 + alpha)``, an mpmath number at ``dps`` digits (exact QQ when
        ``alpha_value`` is rational).
        """
        out = []
        for n in self.elements:
            e = structure.element(n)
            for name, base in e.property_values(self.property):
                if isinstance(alpha_value, type(QQ(1))):
                    out.append((n, name, base, base * (1 + alpha_value)))
                    continue
                with mpmath.workdps(dps):
                    b = mpmath.mpf(int(base.numerator)) / int(base.denominator)
                    out.append((n, name, base, (1 + alpha_value) * b))
        return out


# The receptance engines' numerators (dense and banded): row k of R[:, m] C U (one flint product for the
# rows asked for), x0_k Delta - alpha (...) and the Poly, per DOF: ~ (digits / 1000)^_ROW_POWER, digits
# the Hadamard bound on det Z (every entry of R is a ratio of numbers of about that many digits).
# Fitted on beam chains, every DOF asked for, the numerators' stage alone (benchmarks/bench_memory.py,
# banded, CPU, 2026-12-20, load 3-5): 7.3 s at N = 1000 and 35.9 s at N = 2000 (a power of 1.3 per
# row), and the README's idle N = 4000 run (418 s in all, 191 s of it the solve's model: a power of
# 1.8 from N = 2000): 1.5 between the two, the constant through N = 2000 scaled to the idle machine
# (x 0.91).  The earlier 3.3e-4 / 1.4 (fitted at N = 250..1000) was low by 1.3x at N = 2000.
_ROW_SECONDS = 3.05e-4
_ROW_POWER = 1.5
# Their memory: each coefficient of a numerator held is a rational whose numerator and denominator
# together take about _ROW_COPIES times the bytes of a det_digits-digit integer (the product's terms,
# the coefficient, its Poly).  Measured as (all DOF - tip DOF) peak RSS / (N (r + 1)) with
# benchmarks/bench_memory.py (banded, N = 1000 / 2000, 2026-12-20): 4.1 / 4.5.
_ROW_COPIES = 4.5


def _engine_costs(structure, modification, w, dofs, every=False):
    """``{engine: (seconds, megabytes)}``: the models of :func:`engine_estimates` and :func:`engine_megabytes`.

    ``every``: also the engines that ``"auto"`` does not consider below
    :data:`~antires_sym.engines.banded.BANDED_MIN_N` DOF (banded and
    multimodular run there when asked for by name, and are then checked
    against the limits in force, as ``--verbose`` shows).
    """
    from ..engines import banded, multimodular
    from ..impedance import impedance

    m, D = modification.matrix(structure, w)
    N = structure.N
    # a small model's response builds any row on access (the CLI's sensitivities read every one): all N counted
    rows = N if dofs is None or N <= _EAGER_ROWS else len({structure.dof_index(d) for d in dofs})
    Z = impedance(structure, w)
    solve = banded.estimate(Z, 1 + len(m))
    numerators = _ROW_SECONDS * rows * (solve.det_digits / 1000) ** _ROW_POWER
    r = D.rank()
    held = _ROW_COPIES * rows * (r + 1) * solve.det_digits * banded._BYTES_PER_DIGIT / 1e6
    held *= 1 if Z.domain == QQ else 2  # QQ_I: real and imaginary parts
    dense = solve.with_method("dense")
    out = {"dense": (dense.seconds + numerators, dense.megabytes + held)}
    if structure.damped or (N < banded.BANDED_MIN_N and not every):
        return out
    b = solve.with_method("banded")
    mm = multimodular.estimate(structure, modification, w, dofs)
    out["banded"] = (b.seconds + numerators, b.megabytes + held)
    out["multimodular"] = (mm.seconds, mm.megabytes)
    return out


def engine_estimates(structure, modification, w, dofs=None):
    """Every exact engine's expected CPU seconds for Method 1 on this work (the cost model of ``"auto"``).

    The work is N, the band of Z(w) (in the solver's order), the modification's
    n DOF and rank r, the digits of the exact entries (Hadamard's bound on det Z)
    and the DOF whose numerators are wanted: ``dofs`` (1-based), ``None`` for
    all N.  Each engine's model is its own estimate
    (:func:`antires_sym.engines.banded.estimate` for the n + 1 receptance
    columns, dense or banded, plus the numerators' rows;
    :func:`antires_sym.engines.multimodular.estimate`: primes x the band's
    elimination, the CRT and the reconstruction of (r + 1)(1 + k)
    coefficients), with constants measured on the reference machine
    (:data:`antires_sym.work.REFERENCE`; the figures are in
    benchmarks/README.md, ``bench_speed.py`` section 7).  Only the engines that
    can run are estimated: a damped structure (Z over QQ_I) has only
    ``"dense"``; below :data:`~antires_sym.engines.banded.BANDED_MIN_N` DOF the
    dense solve is a few milliseconds and is the only candidate.  Costs O(nnz(Z)).

    Returns
    -------
    dict
        ``{engine: seconds}``, in the order of :data:`ENGINES`.

    Examples
    --------
    >>> from antires_sym.models.chain import beam_chain
    >>> s, mod = beam_chain(500), Modification((250, 251))
    >>> tip, every = engine_estimates(s, mod, 60, dofs=[999]), engine_estimates(s, mod, 60)
    >>> sorted(tip), min(tip, key=tip.get)
    (['banded', 'dense', 'multimodular'], 'multimodular')
    >>> every["banded"] > tip["banded"] and every["multimodular"] > tip["multimodular"]
    True
    """
    return {e: c[0] for e, c in _engine_costs(structure, modification, w, dofs).items()}


def engine_megabytes(structure, modification, w, dofs=None):
    """Every exact engine's expected peak memory (MB) for Method 1 on this work; auto skips those over the limit.

    The same work as :func:`engine_estimates` (``dofs`` 1-based, ``None`` for
    all N).  Dense and banded: the solve's peak
    (:attr:`~antires_sym.engines.banded.WorkEstimate.megabytes`, the n + 1
    exact columns and the elimination's working set) plus the numerators of
    the DOF asked for, (r + 1) rationals each of about det_digits-digit
    parts; multimodular: its estimate
    (:attr:`~antires_sym.engines.multimodular.MultimodularEstimate.megabytes`:
    one batch of primes plus the coefficients asked for, in the copies the
    reconstruction holds).  Constants measured with
    ``benchmarks/bench_memory.py`` (peak RSS by stage; figures in
    benchmarks/README.md).  Costs O(nnz(Z)).

    Returns
    -------
    dict
        ``{engine: megabytes}``, the engines of :func:`engine_estimates`.

    Examples
    --------
    >>> from antires_sym.models.chain import beam_chain
    >>> s, mod = beam_chain(500), Modification((250, 251))
    >>> tip, every = engine_megabytes(s, mod, 60, dofs=[999]), engine_megabytes(s, mod, 60)
    >>> all(every[e] > tip[e] for e in tip)
    True
    """
    return {e: c[1] for e, c in _engine_costs(structure, modification, w, dofs).items()}


def choose_engine(structure, w, engine="auto", modification=None, dofs=None):
    """The engine :meth:`Modification.response` runs for ``engine`` (one of :data:`ENGINES`).

    ``"auto"`` with a ``modification`` is the engine of least estimated time
    for that work (:func:`engine_estimates`: N, the band, the digits, and the
    DOF asked for, ``dofs``, ``None`` meaning all N) among those whose
    estimated memory (:func:`engine_megabytes`) is within the limit in force
    (:func:`antires_sym.work.current_limits`); when none is,
    :class:`~antires_sym.errors.WorkLimitError` names each engine's estimate
    and the limit.  Without a
    ``modification`` it is the size rule: ``"multimodular"`` for an undamped
    structure of at least :data:`~antires_sym.engines.multimodular.MULTIMODULAR_MIN_N`
    DOF whose impedance has a narrow band
    (:func:`~antires_sym.engines.banded.use_banded`), else ``"dense"``.  A
    damped structure (Z over QQ_I, which only the dense solver takes) gets
    ``"dense"``; any other name is returned as it is (checked).

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> from antires_sym.models.chain import beam_chain
    >>> choose_engine(helicopter(), 60, modification=Modification((12, 19)), dofs=[31])
    'dense'
    >>> choose_engine(beam_chain(500), 60, modification=Modification((250, 251)), dofs=[999])
    'multimodular'
    """
    if engine not in ENGINES:
        raise InputError(f"unknown engine {engine!r}; choose one of {', '.join(ENGINES)}")
    if engine != "auto":
        return engine
    from ..engines import banded, multimodular

    if structure.damped or structure.N < min(multimodular.MULTIMODULAR_MIN_N, banded.BANDED_MIN_N):
        return "dense"
    if modification is not None:
        return _least(structure, _engine_costs(structure, modification, w, dofs), dofs)
    from ..impedance import impedance

    Z = impedance(structure, w)
    if multimodular.use_multimodular(Z):
        return "multimodular"
    return "banded" if banded.use_banded(Z) else "dense"


def _check_named(structure, modification, w, dofs, engine):
    """An engine asked for by name (dense or banded) over the limits in force: WorkLimitError before any work.

    The estimate is the cost model's (:func:`engine_estimates`,
    :func:`engine_megabytes`: the solve plus the numerators held), at any
    size (the solver's own check covers only its solve, and only from
    :data:`~antires_sym.engines.banded.BANDED_MIN_N` DOF); the multimodular
    engine checks its own estimate, and ``"auto"`` takes an engine within the
    memory limit (below BANDED_MIN_N DOF dense, a few milliseconds, unchecked).
    """
    from .. import work

    if structure.damped and engine == "banded":
        return  # refused by the solver itself: the banded elimination works over QQ
    seconds, megabytes = _engine_costs(structure, modification, w, dofs, every=True)[engine]
    max_seconds, max_megabytes = work.current_limits()
    over = [f"{megabytes:.3g} MB, above the limit of {max_megabytes:g} MB (--max-megabytes / "
            "work.limits(max_megabytes=...))"] if megabytes > max_megabytes else []
    over += [f"{work._duration(seconds)}, above the limit of {max_seconds:g} s (--max-seconds / "
             "work.limits(max_seconds=...))"] if seconds > max_seconds else []
    if over:
        asked = f"{structure.N} (every DOF)" if dofs is None else str(len(set(dofs)))
        raise WorkLimitError(f"{engine} exact Method 1 on {structure.name} (N = {structure.N}, {asked} DOF asked "
                             f"for): about {' and '.join(over)} (estimate); choose another engine or raise the "
                             "limit")


def _least(structure, costs, dofs):
    """The engine of least estimated time among those within the memory limit in force, else WorkLimitError."""
    from .. import work

    limit = work.current_limits()[1]
    fits = {e: s for e, (s, mb) in costs.items() if mb <= limit}
    if not fits:
        shown = ", ".join(f"{e} about {mb:.0f} MB" for e, (s, mb) in costs.items())
        asked = f"{structure.N} (every DOF)" if dofs is None else str(len(set(dofs)))
        raise WorkLimitError(f"exact Method 1 on {structure.name} (N = {structure.N}, {asked} DOF asked for): no "
                             f"engine fits the memory limit of {limit:g} MB: {shown} (estimates); ask for fewer DOF "
                             "or raise the limit (--max-megabytes / work.limits(max_megabytes=...))")
    return min(fits, key=fits.get)


def _poly(coeffs):
    """Ascending QQ coefficients as a Poly in alpha."""
    return poly_from_coeffs(coeffs, alpha)


@dataclass(frozen=True, repr=False)
class Antiresonance(Result):
    """The answer to "make DOF k antiresonant": response, classified roots, designs.

    Attributes
    ----------
    dof : int
    response : DofResponse
    roots : tuple of ClassifiedRoot
        Every distinct root of g_k with its class.
    poles : tuple of ClassifiedRoot
    designs : tuple
        For each realizable root, ``(root, designed_values)``.
    tuned : TunedAppendant or None
        Method 3 only: the appendant's interior resonates at w (a tuned
        absorber), so beta cannot retune it and x_k does not depend on beta
        (:class:`antires_sym.methods.design.TunedAppendant` says whether DOF k is then
        antiresonant for every beta or for none).
    """

    dof: int
    response: object
    full: RationalResponse
    roots: tuple
    poles: tuple
    designs: tuple
    tuned: object = None
    units: object = field(default=None, compare=False)
    """The structure's :class:`~antires_sym.units.Units` (designed values carry their unit)."""
    w: object = field(default=None, compare=False)

    @property
    def realizable(self):
        return tuple(r for r in self.roots if r.cls == "antiresonance")

    # -- the result protocol (antires_sym.display) --

    def _units(self):
        return self.units if self.units is not None else Units("none")

    def _summary(self):
        p = self.full.param
        best = f", best {p} = {self.best().text}" if self.realizable else ""
        return f"DOF {self.dof}: {len(self.realizable)} realizable of {len(self.roots)} roots{best}"

    def _rows(self):
        """One row per realizable design: the parameter and each designed value with its unit."""
        u = self._units()
        p = str(self.full.param)
        rows = []
        for root, values in self.designs:
            row = {p: root.root.value, "radius": root.root.radius}
            for v in values:
                *where, name, _base, value = v
                unit = property_unit(u, name)
                key = (f"element {where[0]} " if where else "") + str(name) + (f" ({unit})" if unit else "")
                row[key] = value
            rows.append(row)
        return rows

    def to_dict(self):
        """JSON-ready: the roots, poles and designs (designed values as numbers with their unit)."""
        u = self._units()

        def value(v):
            *where, name, base, designed = v
            out = {"name": str(name), "base": jsonable(base), "value": jsonable(designed),
                   "unit": property_unit(u, name)}
            if where:
                out["element"] = where[0]
            return out

        return {"dof": self.dof, "param": str(self.full.param), "description": self.full.description,
                "w": jsonable(self.w), "roots": self.roots.to_dict()["roots"] if hasattr(self.roots, "to_dict")
                else [r.to_dict() for r in self.roots],
                "poles": [r.to_dict() for r in self.poles],
                "designs": [{"root": r.to_dict(), "values": [value(v) for v in vals]} for r, vals in self.designs],
                "units": u.to_dict()}

    def plot(self, ax=None, **kwargs):
        """|x_k| against the parameter, roots and poles marked (:func:`antires_sym.plots.parameter_response`)."""
        from ..plots import parameter_response

        return parameter_response(self, self.dof, ax=ax, **kwargs)

    def _repr_html_(self):
        """Jupyter: the DOF's response (factored) and its root and pole tables."""
        head = f"<p><b>DOF {self.dof}</b>: {self.full.description}</p>"
        latex = self.response._repr_latex_()
        roots = self.roots._repr_html_() if hasattr(self.roots, "_repr_html_") else str(self.roots)
        poles = self.poles._repr_html_() if hasattr(self.poles, "_repr_html_") else str(self.poles)
        designs = html_table(self._rows(), caption="realizable designs") if self.designs else ""
        return f"{head}<p>{latex}</p>{designs}<p>roots of g_{self.dof}:</p>{roots}<p>poles:</p>{poles}"

    def best(self):
        """The realizable root nearest to no change (smallest |p - p0|), or NoSolutionError."""
        if not self.realizable:
            raise NoSolutionError(f"DOF {self.dof} has no realizable antiresonance")
        p0 = 0 if self.full.param == alpha else 1
        by_root = {id(r.root): r for r in self.realizable}
        return by_root[id(nearest([r.root for r in self.realizable], p0))]


def antiresonance(structure, modification, dof, w, *, dps=30, engine="auto"):
    """Make DOF ``dof`` antiresonant by Method 1: every root of g_dof, classified.

    ``engine`` is that of :meth:`Modification.response` (only DOF ``dof``'s
    numerator is computed by the multimodular engine).

    Examples
    --------
    >>> from antires_sym.models import helicopter
    >>> a = antiresonance(helicopter(), Modification((12, 19)), 31, w=60, dps=6)
    >>> [(r.text, r.cls) for r in a.roots]  # doctest: +NORMALIZE_WHITESPACE
    [('-1.46900', 'cancelled'), ('-0.993563', 'antiresonance'),
     ('-0.986835', 'cancelled'), ('-0.760253', 'antiresonance')]
    >>> a.best().text
    '-0.760253'
    """
    from .. import _args

    _args.structure(structure)
    _args.instance(modification, Modification, "modification", "a Modification (elements, property)")
    dof = _args.dof(structure, dof)
    dps = _args.dps(dps)
    if structure.damped:
        raise NotSupportedError(
            f"{structure.name} is damped: x_{dof} has complex coefficients and a real alpha cannot in general "
            "make it exactly zero; use antires_sym.methods.damped.minimize_amplitude for the alpha of least amplitude")
    resp = modification.response(structure, w, engine=engine, dofs=[dof])
    dr = resp[dof]
    roots = dr.roots(dps)
    designs = tuple((r, modification.designed_values(structure, design_value(r.root, resp.lower, dps), dps))
                    for r in roots if r.cls == "antiresonance")
    return Antiresonance(dof, dr, resp, roots, resp.poles(dps), designs, units=structure.units, w=w)


def design_value(root, lower, dps):
    """A realizable root as an mpmath number whose distance to ``lower`` is certified to ``dps`` digits.

    The designed values (base (1 + alpha), beta base) come from this, not from
    the root's ``dps``-digit text: at alpha = -1 + 1e-24 the text
    "-1.000000000" would give a designed EI of 0.  Exact (QQ) for a rational
    root.
    """
    if root.exact is not None:
        return root.exact
    d = offset(root, lower, dps + 2)
    return mpmath.fadd(int(lower.numerator) / mpmath.mpf(int(lower.denominator)), d, exact=True)
