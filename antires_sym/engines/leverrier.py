"""Faddeev-LeVerrier: the characteristic polynomial and adjugate of G together.

For an n x n matrix G the recursion (paper Eq. 14, "Leverrier's algorithm")

    B_0 = I,    c_k = -tr(G B_{k-1}) / k,    B_k = G B_{k-1} + c_k I

gives det(lambda I - G) = lambda^n + c_1 lambda^(n-1) + ... + c_n and
adj(lambda I - G) = sum_k lambda^(n-1-k) B_k, with B_n = 0 (Cayley-Hamilton).

Method 1 needs the resolvent of I + alpha G.  Substituting lambda = -1/alpha,

    Delta(alpha) = det(I + alpha G)   = sum_k (-1)^k c_k alpha^k,
    adj(I + alpha G)                  = sum_k (-1)^k B_k alpha^k,

so u = (I + alpha G)^-1 w has numerators sum_k (-1)^k (B_k w) alpha^k over
Delta(alpha).  The paper writes the same thing in s = 1/alpha (Eqs. 14-16).

The recursion is written once, over a *backend*: :data:`EXACT` runs it on
SymPy DomainMatrix over a field (QQ, QQ_I; exact), :data:`FLOAT` on NumPy
arrays (float64/complex128).
"""

__all__ = ["faddeev_leverrier", "resolvent", "EXACT", "FLOAT"]


class _Exact:
    """DomainMatrix over a field K."""

    name = "exact"

    @staticmethod
    def size(G):
        return G.shape[0]

    @staticmethod
    def eye(G):
        return G.eye(G.shape[0], G.domain).to_dense()

    @staticmethod
    def matmul(A, B):
        return A * B

    @staticmethod
    def trace(A):
        return sum(A.diagonal(), A.domain.zero)

    @staticmethod
    def shift(A, c, eye):
        return A + eye * c

    @staticmethod
    def divide(c, k, G):
        return c / G.domain(k)

    @staticmethod
    def is_zero(A):
        return A.is_zero_matrix

    @staticmethod
    def one(G):
        return G.domain.one


class _Float:
    """NumPy arrays."""

    name = "float"

    @staticmethod
    def size(G):
        return G.shape[0]

    @staticmethod
    def eye(G):
        import numpy as np  # lazily: `import antires_sym` does not load NumPy

        return np.eye(G.shape[0], dtype=G.dtype)

    @staticmethod
    def matmul(A, B):
        return A @ B

    @staticmethod
    def trace(A):
        return A.trace()

    @staticmethod
    def shift(A, c, eye):
        return A + c * eye

    @staticmethod
    def divide(c, k, G):
        return c / k

    @staticmethod
    def is_zero(A):
        return False  # a float B_n is never exactly zero; not checked

    @staticmethod
    def one(G):
        return G.dtype.type(1)


EXACT = _Exact()
FLOAT = _Float()


def faddeev_leverrier(G, backend=EXACT):
    """Coefficients c_0..c_n of det(lambda I - G) and the matrices B_0..B_{n-1}.

    Parameters
    ----------
    G : DomainMatrix over a field, or numpy.ndarray
        A square matrix.
    backend : EXACT or FLOAT

    Returns
    -------
    c : list
        c[0] = 1, and det(lambda I - G) = sum_k c[k] lambda^(n-k).
    B : list
        B[k], k = 0..n-1, with adj(lambda I - G) = sum_k lambda^(n-1-k) B[k].

    Examples
    --------
    >>> from sympy import QQ
    >>> from sympy.polys.matrices import DomainMatrix
    >>> G = DomainMatrix([[QQ(2), QQ(1)], [QQ(0), QQ(3)]], (2, 2), QQ)
    >>> c, B = faddeev_leverrier(G)
    >>> c
    [1, -5, 6]
    """
    ops = backend
    n = ops.size(G)
    eye = ops.eye(G)
    c, Bs = [ops.one(G)], []
    B = eye
    for k in range(1, n + 1):
        Bs.append(B)
        GB = ops.matmul(G, B)
        ck = ops.divide(-ops.trace(GB), k, G)
        c.append(ck)
        B = ops.shift(GB, ck, eye)
    if ops.name == "exact" and not ops.is_zero(B):  # pragma: no cover - Cayley-Hamilton
        raise ArithmeticError("Faddeev-LeVerrier: B_n is not zero")
    return c, Bs


def resolvent(G, w, backend=EXACT):
    """Delta(alpha) = det(I + alpha G) and the numerators of (I + alpha G)^-1 w.

    Returns
    -------
    Delta : list
        Ascending coefficients: Delta(alpha) = sum_k Delta[k] alpha^k.
    U : matrix (n x n) in the backend's type
        Column k holds the coefficient of alpha^k in adj(I + alpha G) w, so
        u(alpha) = (sum_k U[:, k] alpha^k) / Delta(alpha)  (paper Eqs. 13-15).
    """
    if backend is EXACT:
        fast = _resolvent_flint(G, w)
        if fast is not None:
            return fast
    c, Bs = faddeev_leverrier(G, backend)
    n = len(Bs)
    Delta = [c[k] if k % 2 == 0 else -c[k] for k in range(n + 1)]
    cols = [Bk * w if backend is EXACT else Bk @ w for Bk in Bs]
    cols = [col if k % 2 == 0 else -col for k, col in enumerate(cols)]
    if backend is EXACT:
        if n == 0:
            return Delta, None
        U = cols[0].hstack(*cols[1:]) if n > 1 else cols[0]
    else:
        import numpy as np

        U = np.column_stack(cols) if n else np.zeros((0, 0), dtype=G.dtype)
    return Delta, U


def _resolvent_flint(G, w):
    """:func:`resolvent` of an exact G and w held by flint (DomainMatrix over QQ), or None for any other.

    The same Delta and U (exact, so ``==``) with fewer products: c_k from
    flint's characteristic polynomial det(lambda I - G), then the columns
    b_k = B_k w by the recursion's own matrix-vector form
    b_0 = w, b_k = G b_(k-1) + c_k w (multiply B_k = G B_(k-1) + c_k I by w):
    n - 1 matrix-vector products instead of n matrix products and n
    matrix-vector products.
    """
    import flint
    from sympy import QQ

    if G.domain != QQ or w.domain != QQ or G.shape[0] == 0:
        return None
    Gf, wf = getattr(G.rep, "rep", None), getattr(w.rep, "rep", None)
    if not (isinstance(Gf, flint.fmpq_mat) and isinstance(wf, flint.fmpq_mat)):
        return None
    from sympy.polys.matrices import DomainMatrix
    from sympy.polys.matrices._dfm import DFM

    n = Gf.nrows()
    cp = Gf.charpoly().coeffs()  # ascending: lambda^0 .. lambda^n (monic)
    c = [cp[n - k] for k in range(n + 1)]  # det(lambda I - G) = sum_k c[k] lambda^(n-k)
    Delta = [c[k] if k % 2 == 0 else -c[k] for k in range(n + 1)]
    m = wf.ncols()
    U = flint.fmpq_mat(n, n * m)
    b = wf
    for k in range(n):
        if k:
            b = Gf * b + wf * c[k]
        for i in range(n):
            for j in range(m):
                U[i, k * m + j] = b[i, j] if k % 2 == 0 else -b[i, j]
    return Delta, DomainMatrix.from_rep(DFM(U, (n, n * m), QQ))
