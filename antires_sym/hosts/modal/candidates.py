"""Searches on a modal model: the candidates, the search, and the coupled modal model's natural frequencies.

:func:`search` runs :func:`antires_sym.search.search` on the host of a :class:`ModalModel` with the
candidates of :func:`modal_candidates`; its float margins to resonance are the natural frequencies of
:func:`coupled_structure`, the modes with the appendants coupled.
"""

from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from ...errors import InputError, NotSupportedError
from ...rational import as_rational
from .model import ALL_ROWS

# -- the coupled modal model: its natural frequencies -------------------------------------------

def coupled_structure(view, appendants, name=None):
    """The modes with appendants coupled, as an exact :class:`~antires_sym.model.Structure`.

    In the coordinates (q, u_I) -- the modal coordinates q (one per mode) and
    the appendants' interior DOF -- a boundary DOF h of the host is
    x_h = phi_h q, so with T mapping (q, u_I) to each appendant's local DOF,

        M_c = diag(m_r) + sum T^T M_A T,      K_c = diag(m_r lambda_r) + sum T^T K_A T,

    exactly (the modal model's kinetic and strain energies plus the
    appendants').  Its natural frequencies are those of the coupled modal
    model; the residual term is not in it (the modes left out are absent).
    ``view`` numbers the appendants' host DOF (a host's ``structure``);
    ``appendants``: Appendant objects or (appendant, scale) pairs.
    """
    from ...methods.appendant import _designs
    from ...model import Structure

    m = view.model
    apps = []
    for a in appendants:
        a, sc = (a if isinstance(a, tuple) else (a, 1))
        apps.append(a.scaled(sc) if sc != 1 else a)
    apps = list(_designs(apps))
    nm = m.n_modes
    n = nm + sum(len(a.interior) for a in apps)
    mm = m.modal_mass or (QQ(1),) * nm
    Ml = [[QQ(0)] * n for _ in range(n)]
    Kl = [[QQ(0)] * n for _ in range(n)]
    for r in range(nm):
        Ml[r][r] = mm[r]
        Kl[r][r] = mm[r] * m.eigenvalues[r]
    off = nm
    for a in apps:
        host = dict(a.boundary)
        T = []  # one row per local DOF: its coefficients on the n coordinates (sparse: {col: value})
        interior = {k: off + i for i, k in enumerate(a.interior)}
        for k in range(1, a.n + 1):
            if k in host:
                row = m.phi(m._index[view.labels[host[k] - 1]])
                T.append({r: v for r, v in enumerate(row) if v})
            else:
                T.append({interior[k]: QQ(1)})
        off += len(a.interior)
        for A, out in ((a.M.to_list(), Ml), (a.K.to_list(), Kl)):
            for i, Ti in enumerate(T):
                for j, Tj in enumerate(T):
                    v = A[i][j]
                    if not v:
                        continue
                    for p, x in Ti.items():
                        for q, y in Tj.items():
                            out[p][q] += x * v * y
    f = DomainMatrix([[QQ(0)] for _ in range(n)], (n, 1), QQ)
    labels = tuple(f"mode {r + 1}" for r in range(nm)) + tuple(
        f"{a.name}: {a.labels[k - 1]}" for a in apps for k in a.interior)
    return Structure(DomainMatrix(Ml, (n, n), QQ), DomainMatrix(Kl, (n, n), QQ), f, labels=labels,
                     name=name or f"{m.name} with {', '.join(a.name for a in apps)} (modal coordinates)")


def coupled_natural_frequencies(view, appendants):
    """The natural frequencies (rad/s, float64, ascending) of the modal model with ``appendants`` coupled.

    The float eigenvalues of :func:`coupled_structure` (``scipy.linalg.eigh``):
    uncertified; for certified ones give that structure to
    :func:`antires_sym.zeros.natural_frequencies`.
    """
    import numpy as np
    import scipy.linalg

    s = coupled_structure(view, appendants)
    K = np.array([[float(v) for v in row] for row in s.K.to_list()])
    M = np.array([[float(v) for v in row] for row in s.M.to_list()])
    lam = scipy.linalg.eigh(K, M, eigvals_only=True)
    return np.sqrt(np.clip(lam, 0, None))


def _float_margins(res, view, ws):
    """The search rows with the float margin to the nearest natural frequency of each coupled design."""
    from dataclasses import replace

    by_index = {c.index: c for c in res.candidates}
    rows = []
    for r in res.rows:
        if r.cls != "antiresonance" or not r.realizable:
            rows.append(r)
            continue
        d = by_index[r.candidate].design(view)
        w = float(as_rational(r.w))
        fr = coupled_natural_frequencies(view, [(d.appendant, as_rational(r.value))])
        near = min(fr, key=lambda x: abs(x - w))
        rows.append(replace(r, margin=f"{100 * abs(near - w) / w:.6g}", resonance=f"{near:.6g}"))
    return replace(res, rows=tuple(rows))


# -- search on a modal host ------------------------------------------------------------------

def modal_candidates(view, kinds=("mass", "spring", "absorber"), dofs=None, bases=None):
    """Method 3 candidates of :func:`antires_sym.search.search` at DOF of a modal host.

    A point mass, a grounded spring or an absorber at each of ``dofs``
    (host DOF numbers of ``view``; default every DOF of the view), from the
    base designs ``bases`` (:class:`antires_sym.search.Bases`).  A beam needs
    an element table (its length between host nodes) and is refused.
    """
    from ...search import APPENDANTS, Bases, Candidate

    bases = bases if bases is not None else Bases()
    for k in kinds:
        if k not in APPENDANTS:
            raise InputError(f"unknown appendant {k!r}; choose from {', '.join(APPENDANTS)}")
        if k == "beam":
            raise NotSupportedError("a beam candidate needs the host's element table (the distance between its "
                                    "end nodes); a modal model has none: search point masses, springs or absorbers")
    dofs = list(range(1, view.N + 1)) if dofs is None else [view.dof_number(d) if isinstance(d, str) else d
                                                             for d in dofs]
    for d in dofs:
        view.dof_index(d)
    out = [(k, d) for k in kinds for d in dofs]
    if not out:
        raise InputError("the candidate set is empty")
    return tuple(Candidate(i, k, where=(d,), bases=bases) for i, (k, d) in enumerate(out))


def search(model, dofs, ws, load, *, at=None, kinds=("mass", "spring", "absorber"), bases=None, dps=15,
           margins="none", **kwargs):
    """:func:`antires_sym.search.search` on a modal model: every appendant candidate at every target.

    Parameters
    ----------
    model : ModalModel
    dofs : sequence
        Target DOF (labels or the model's 1-based numbers).
    ws : sequence of rational-like
        Target frequencies, rad/s.
    load : dict
        ``{dof: force}``.
    at : sequence, optional
        DOF where candidates go (default the targets).
    kinds : sequence of str
        From point masses ("mass"), grounded springs ("spring"), absorbers.
    margins : {"none", "float"}
        The margin to the nearest natural frequency of each design's coupled
        modal model (:func:`coupled_natural_frequencies`, float64, the
        residual left out); certified margins (from M and K) are refused by
        name.

    Returns
    -------
    (SearchResult, ModalDOFs)
        The rows name the host's DOF numbers; the view maps them to labels.
    """
    from ...search import search as _search

    if margins not in ("none", "float"):
        raise NotSupportedError("the search's certified margins to resonance are computed from the model's M and "
                                "K, which a modal model does not have: search it with margins='float' (the coupled "
                                "modal model's natural frequencies, coupled_natural_frequencies) or 'none'")
    if model.damped:
        raise NotSupportedError(f"{model.name} is damped: a real beta cannot in general make a DOF exactly zero; "
                                "search the undamped modes")
    targets = [model.labels[model.index(d)] for d in dofs]
    places = targets if at is None else [model.labels[model.index(d)] for d in at]
    cols = list(dict.fromkeys(places + targets))
    rows = None if model.n_dof <= ALL_ROWS else \
        list(dict.fromkeys(cols + [model.labels[model.index(d)] for d in load]))
    host = model.host(ws[0], load, rows=rows, columns=cols)
    view = host.structure
    cands = modal_candidates(view, kinds, [view.dof_number(p) for p in places], bases)
    res = _search(view, cands, [view.dof_number(t) for t in targets], ws, dps=dps, margins="none", **kwargs)
    if margins == "float":
        res = _float_margins(res, view, ws)
    return res, view
