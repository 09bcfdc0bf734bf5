"""The first-order effect of relative errors in measured data on a design (package docstring): the bound
kappa of :func:`data_sensitivity` for one design and :func:`several_data_sensitivity` for several at once.
"""

from dataclasses import dataclass

import mpmath

from ...display import Result
from ...errors import InputError, MissingDataError, NotSupportedError
from ...rational import as_rational
from .host import _mpc

# -- sensitivity of a design to the data -------------------------------------------------

@dataclass(frozen=True, repr=False)
class DataSensitivity(Result):
    """First-order effect of a relative error in the measured data on one design quantity.

    ``absolute`` = sum over the measured entries e of abs(dq/de) abs(e): a
    relative error eps in every entry changes q by at most ``absolute`` * eps.
    ``relative`` = ``absolute`` / abs(q) (None when q = 0).  ``entries`` is
    the number of measured entries q depends on; ``gradient`` maps each
    measured pair (response, reference) to dq/dR (mpmath numbers).
    """

    quantity: str
    value: object
    absolute: object
    relative: object
    entries: int
    gradient: dict = None

    def _summary(self):
        rel = "" if self.relative is None else f", relative {mpmath.nstr(self.relative, 3)}"
        return f"{self.quantity}: absolute {mpmath.nstr(self.absolute, 3)}{rel} ({self.entries} entries)"

    def _row(self):
        return {"quantity": self.quantity, "value": self.value, "absolute": self.absolute,
                "relative": self.relative, "entries": self.entries}

    def to_dict(self, digits=6):
        return {"quantity": self.quantity, "entries": self.entries,
                "absolute": mpmath.nstr(self.absolute, digits),
                "relative": None if self.relative is None else mpmath.nstr(self.relative, digits)}

    def text(self):
        if self.relative is None:
            return (f"a relative error eps in the {self.entries} entries used changes {self.quantity} "
                    f"(= 0) by up to {mpmath.nstr(self.absolute, 3)} eps")
        return (f"a relative error eps in the {self.entries} entries used moves {self.quantity} by up to "
                f"{mpmath.nstr(self.relative, 3)} eps (relative, first order)")


def data_sensitivity(host, appendants, dof, *, beta=None, designed=0, dps=30):
    """Sensitivity of a design on a measured host to a relative error in the data.

    For Method 2 (``beta=None``): the coupled response x_dof of ``host`` with
    ``appendants``.  For Method 3: the root ``beta`` (a number) that makes
    x_dof zero, appendant ``appendants[designed]`` scaled by beta.

    Derivation: the coupled solve is the bordered system A X = b of
    :func:`~antires_sym.methods.appendant.couple`, X = [x_B, u_I], with
    A = [[I + R_BB L_B, R_BB L_I], [Y_IB E, Y_II]], b = [R_B f, 0], the
    appendants' boundary force phi = L X and x_k = R_k f - R_kB phi.  With
    y = A^-T c, c = -L^T R_kB^T, first-order perturbation gives

        dx_k/dR_kf = 1,  dx_k/dR_kB[p] = -phi_p,  dx_k/dR_Bf[i] = y_i,
        dx_k/dR_BB[i, p] = -y_i phi_p,
        dx_k/dbeta = -R_kB L_d X - y^T [R_BB L_d X; 0]

    (L_d: the designed appendant's part of L per unit beta), and
    dbeta/de = -(dx_k/de) / (dx_k/dbeta) at the root.  R_k f and R_B f are
    sums over the loaded references; a measured entry that appears in several
    places (k in B, reciprocity) gets the sum of its derivatives.

    Returns
    -------
    DataSensitivity
    """
    from ...methods.appendant import _designs

    if hasattr(host, "data_sensitivity"):  # a host whose data are not the entries themselves (a modal model)
        return host.data_sensitivity(appendants, dof, beta=beta, designed=designed, dps=dps)
    apps = list(_designs(appendants))
    with mpmath.workdps(dps + 10):
        if beta is None:
            xk, grads, _, klab = _coupled_derivatives(host, apps, [mpmath.mpf(1)] * len(apps), dof)
            absolute = _weighted(host, grads)
            rel = absolute / abs(xk) if xk != 0 else None
            return DataSensitivity(f"x_{klab}", xk, absolute, rel, len(grads), grads)
        b = beta if isinstance(beta, (mpmath.mpf, mpmath.mpc)) else _mpc(as_rational(beta, "beta"))
        scales = [b if i == designed else mpmath.mpf(1) for i in range(len(apps))]
        _, grads, dscale, _ = _coupled_derivatives(host, apps, scales, dof)
        dbeta = dscale[designed]
        if dbeta == 0:
            raise NotSupportedError(f"beta = {mpmath.nstr(b, 10)} is a multiple root: it has no derivative "
                                    "with respect to the data")
        absolute_beta = _weighted(host, grads) / abs(dbeta)
        return DataSensitivity("beta", b, absolute_beta, absolute_beta / abs(b), len(grads),
                               {key: -g / dbeta for key, g in grads.items()})


def several_data_sensitivity(hosts, appendants, targets, values, *, names=None, dps=30):
    """Sensitivity of a several-parameter design on measured hosts to a relative error in the data.

    ``appendants`` A_1..A_p are scaled by the parameters beta_1..beta_p =
    ``values``, a solution of the square system x_{k_i}(w_i; beta) = 0 for
    the ``targets`` (dof, w) (i = 1..p); ``hosts(w)`` is the measured host at
    w.  With J = d x_k / d beta (p x p) and G = d x_k / d R_e over the measured
    entries e of every target frequency (the derivatives of
    :func:`data_sensitivity`), the implicit function theorem gives
    d beta / d R = -J^-1 G, and for each beta_i the first-order bound
    sum_e abs(d beta_i / d R_e) abs(R_e) / abs(beta_i) of a relative error in
    every entry.  Entries are keyed ``(w, (response, reference))`` when the
    targets have several frequencies, else ``(response, reference)``.

    Returns
    -------
    list of DataSensitivity, one per parameter.

    Raises
    ------
    InputError
        Not a square system (as many targets as appendants).
    NotSupportedError
        J is singular at the solution (a multiple solution: no derivative).
    """
    from ...methods.appendant import _designs

    apps = list(_designs(appendants))
    targets = list(targets)
    p = len(apps)
    if len(targets) != p or len(values) != p:
        raise InputError(f"the data sensitivity of a several-parameter design needs a square system: "
                         f"{p} appendants, {len(targets)} targets, {len(values)} values")
    names = list(names or (f"beta{i + 1}" for i in range(p)))
    several = len({w for _, w in targets}) > 1
    with mpmath.workdps(dps + 10):
        b = [v if isinstance(v, (mpmath.mpf, mpmath.mpc)) else _mpc(as_rational(v, "beta")) for v in values]
        J = mpmath.matrix(p, p)
        rows, sizes = [], {}
        for i, (dof, w) in enumerate(targets):
            host = hosts(w)
            _, grads, dscale, _ = _coupled_derivatives(host, apps, b, dof)
            for j in range(p):
                J[i, j] = dscale[j]
            keyed = {((w, key) if several else key): g for key, g in grads.items()}
            rows.append(keyed)
            for key, e in zip(keyed, grads):
                sizes[key] = abs(_mpc(host.data.entries[e]))
        try:
            Jinv = mpmath.inverse(J)
        except ZeroDivisionError:
            raise NotSupportedError("the Jacobian of the targets in the parameters is singular at this solution "
                                    "(a multiple solution): it has no derivative with respect to the data") from None
        out = []
        for i in range(p):
            grad = {}
            for t, keyed in enumerate(rows):
                for key, g in keyed.items():
                    grad[key] = grad.get(key, 0) - Jinv[i, t] * g
            absolute = sum((abs(g) * sizes[key] for key, g in grad.items()), mpmath.mpf(0))
            out.append(DataSensitivity(names[i], b[i], absolute, absolute / abs(b[i]) if b[i] != 0 else None,
                                       len(grad), grad))
        return out


def _weighted(host, grads):
    """sum_e abs(dq/de) abs(e) over the measured entries e."""
    return sum((abs(g) * abs(_mpc(host.data.entries[key])) for key, g in grads.items()), mpmath.mpf(0))


def _coupled_derivatives(host, apps, scales, dof):
    """(x_k, {measured pair: dx_k/dR}, [dx_k/dscale_j], label of k) for appendants scaled by ``scales``.

    The derivation is in :func:`data_sensitivity`; mpmath at the working precision.
    """
    from ...methods.appendant import union_boundary

    s = host.structure
    labels = s.labels
    k = s.dof_index(dof)
    B = union_boundary(apps)
    nB = len(B)
    pos = {h: i for i, h in enumerate(B)}
    w = host.w
    loads = [(lab, _mpc(as_rational(v))) for lab, v in host.load.items()]

    def R(i_lab, j_lab):
        v = host.data.entry(i_lab, j_lab, host.reciprocity)
        if v is None:
            raise MissingDataError(f"{host.data.name}: R[{i_lab}, {j_lab}] is missing")
        return _mpc(v)

    blab = [labels[h - 1] for h in B]
    RBB = mpmath.matrix(nB, nB)
    for i in range(nB):
        for q in range(nB):
            RBB[i, q] = R(blab[i], blab[q])
    RBf = [sum((R(blab[i], lab) * fv for lab, fv in loads), mpmath.mpf(0)) for i in range(nB)]
    klab = labels[k]
    RkB = [R(klab, blab[q]) for q in range(nB)]
    # the bordered system; Ls[j]: appendant j's part of L per unit scale
    parts = [a.partition(w) for a in apps]
    sizes = [P[0].shape[0] for P in parts]
    n = nB + sum(sizes)
    L = mpmath.matrix(nB, n)
    Ls = [mpmath.matrix(nB, n) for _ in apps]
    A = mpmath.eye(n)
    off = nB
    for ai, (a, (YII, YIB, YBI, YBB), nI) in enumerate(zip(apps, parts, sizes)):
        idx = [pos[h] for h in a.host_dofs]
        sc = scales[ai]
        YBBl, YBIl = YBB.to_list(), YBI.to_list()
        YIBl, YIIl = YIB.to_list(), YII.to_list()
        for r, q in enumerate(idx):
            for c, q2 in enumerate(idx):
                Ls[ai][q, q2] += _mpc(YBBl[r][c])
            for c in range(nI):
                Ls[ai][q, off + c] += _mpc(YBIl[r][c])
        for r in range(nI):  # the interior rows Y_IB x_B + Y_II u_I = 0 do not depend on the scale
            for c, q in enumerate(idx):
                A[off + r, q] = _mpc(YIBl[r][c])
            for c in range(nI):
                A[off + r, off + c] = _mpc(YIIl[r][c])
        L += sc * Ls[ai]
        off += nI
    RL = RBB * L
    for i in range(nB):
        for j in range(n):
            A[i, j] += RL[i, j]
    rhs = mpmath.matrix([[v] for v in RBf] + [[0] for _ in range(n - nB)])
    X = mpmath.lu_solve(A, rhs)
    phi = L * X
    xk = sum((R(klab, lab) * fv for lab, fv in loads), mpmath.mpf(0)) - \
        sum((RkB[q] * phi[q] for q in range(nB)), mpmath.mpf(0))
    c = mpmath.matrix(n, 1)
    for j in range(n):
        c[j] = -sum((L[q, j] * RkB[q] for q in range(nB)), mpmath.mpf(0))
    y = mpmath.lu_solve(A.T, c)
    grads = {}

    def add(i_lab, j_lab, d):
        key = host.data.source(i_lab, j_lab, host.reciprocity)
        grads[key] = grads.get(key, 0) + d

    for lab, fv in loads:
        add(klab, lab, fv)
        for i in range(nB):
            add(blab[i], lab, y[i] * fv)
    for q in range(nB):
        add(klab, blab[q], -phi[q])
        for i in range(nB):
            add(blab[i], blab[q], -y[i] * phi[q])
    dscale = []
    for Lj in Ls:
        LjX = Lj * X
        RLjX = RBB * LjX
        dscale.append(-sum((RkB[q] * LjX[q] for q in range(nB)), mpmath.mpf(0))
                      - sum((y[i] * RLjX[i] for i in range(nB)), mpmath.mpf(0)))
    return xk, grads, dscale, klab
