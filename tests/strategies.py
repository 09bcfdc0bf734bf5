"""Hypothesis strategies: small random exact structures, modifications and appendants.

Every structure is assembled from random elements over QQ (small rational
entries), so M and K are exact, symmetric and positive definite by
construction: each element's matrices are sums of rank-one terms v v^T
(positive semidefinite, of random rank), on a random subset of the DOF
(random sparsity), and every DOF carries a positive ground spring and a
positive point mass.  A Method 1 modification takes a random nonempty subset
of the elements and scales their stiffness or mass; its rank is the rank of
the sum of their matrices.  A Method 3 appendant has its own random SPD M_A,
K_A and a random boundary map onto distinct host DOF.

Profiles (``ANTIRES_HYPOTHESIS_PROFILE``): ``ci`` (the default) and
``thorough``.  The chosen one is loaded as the default of every hypothesis test
(``tests/conftest.py`` imports this module first), so tests with their own
``@settings`` inherit it too.

* ``ci``: derandomized (the examples are a function of the test's source, the
  same on every machine and in every run), bounded (``examples(n)`` caps each
  test), a deadline per example, and no shrink phase: a failure is reported as
  the example that failed, with the blob to reproduce it, so a slow shrink (more
  than 5 minutes was seen) never decides a CI run.
* ``thorough``: about 8 times the examples, random, with shrinking (for a
  developer hunting a case; not for CI).

Hypothesis (since 6.131 or so) also draws constants it finds in the source of
the *local* modules imported so far.  That set depends on which tests ran
earlier in the same process (the test order, the pytest-xdist worker) and on
whether ``antires_sym`` is imported from the checkout or from site-packages, so
a derandomized test got different examples from run to run.
:func:`_no_local_constants` switches that pool off (hypothesis' own global
constants stay), so the ``ci`` examples depend on the test alone
(``tests/test_hypothesis_profile.py``).
"""

import os
from datetime import timedelta
from fractions import Fraction

from hypothesis import HealthCheck, Phase, settings
from hypothesis import strategies as st
from sympy import QQ
from sympy.polys.matrices import DomainMatrix

from antires_sym.methods.appendant import Appendant
from antires_sym.model import Element, Structure


def _no_local_constants():
    """Stop hypothesis from drawing constants mined from the local modules in ``sys.modules``.

    Returns True when the pool was switched off, False on a hypothesis without
    it (older releases) or with a different internal layout (then its own
    behaviour stands; the pinned version in ``constraints/ci.txt`` has it).
    """
    try:
        from hypothesis.internal.conjecture import providers
    except ImportError:
        return False
    if not (hasattr(providers, "_get_local_constants") and hasattr(providers, "Constants")):
        return False
    empty = providers.Constants()
    providers._get_local_constants = lambda: empty
    return True


LOCAL_CONSTANTS_OFF = _no_local_constants()

_HEALTH = [HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large]
# A guard against a runaway example, not a timing test: the cross-check examples take 0.1-0.25 s each
# on average (measured alone), so 20 s holds on 2 busy cores too.
DEADLINE = timedelta(seconds=20)
settings.register_profile(
    "ci", max_examples=120, deadline=DEADLINE, derandomize=True, print_blob=True, suppress_health_check=_HEALTH,
    phases=(Phase.explicit, Phase.reuse, Phase.generate, Phase.target))
settings.register_profile(
    "thorough", max_examples=1000, deadline=None, print_blob=True, suppress_health_check=_HEALTH)
PROFILE_NAME = os.environ.get("ANTIRES_HYPOTHESIS_PROFILE", "ci")
settings.load_profile(PROFILE_NAME)
PROFILE = settings.get_profile(PROFILE_NAME)


def examples(n_ci):
    """``settings`` for a test: ``n_ci`` examples under the ci profile, scaled up under thorough."""
    scale = PROFILE.max_examples / 120
    return settings(PROFILE, max_examples=max(1, int(n_ci * scale)))


small_int = st.integers(-3, 3)
positive = st.fractions(min_value=Fraction(1, 4), max_value=4, max_denominator=8)


def _q(x):
    return QQ(x.numerator, x.denominator)


@st.composite
def psd(draw, n, max_rank=None):
    """An n x n exact positive semidefinite matrix of random rank (sum of v v^T, integer v)."""
    rank = draw(st.integers(1, max_rank or n))
    A = [[QQ(0)] * n for _ in range(n)]
    for _ in range(rank):
        v = draw(st.lists(small_int, min_size=n, max_size=n).filter(any))
        c = _q(draw(positive))
        for i in range(n):
            for j in range(n):
                A[i][j] += c * v[i] * v[j]
    return DomainMatrix(A, (n, n), QQ)


@st.composite
def structures(draw, min_n=2, max_n=5, max_elements=4):
    """A random Structure with 1..max_elements random elements (plus ground springs and masses)."""
    N = draw(st.integers(min_n, max_n))
    elements = []
    for number in range(1, draw(st.integers(1, max_elements)) + 1):
        size = draw(st.integers(1, min(3, N)))
        dofs = tuple(sorted(draw(st.lists(st.integers(1, N), min_size=size, max_size=size, unique=True))))
        has_mass = draw(st.booleans())
        Ke = draw(psd(size))
        Me = draw(psd(size)) if has_mass else DomainMatrix.zeros((size, size), QQ)
        elements.append(Element(number, dofs, Ke, Me, (("k", QQ(1)),) + ((("m", QQ(1)),) if has_mass else ()),
                                "random"))
    K = [[QQ(0)] * N for _ in range(N)]
    M = [[QQ(0)] * N for _ in range(N)]
    for e in elements:
        for a, i in enumerate(e.dofs):
            for b, j in enumerate(e.dofs):
                K[i - 1][j - 1] += e.stiffness.to_list()[a][b]
                M[i - 1][j - 1] += e.mass.to_list()[a][b]
    for i in range(N):  # ground springs and point masses: K, M > 0
        K[i][i] += _q(draw(positive))
        M[i][i] += _q(draw(positive))
    f = draw(st.lists(small_int, min_size=N, max_size=N).filter(any))
    return Structure(M=DomainMatrix(M, (N, N), QQ), K=DomainMatrix(K, (N, N), QQ),
                     f=DomainMatrix([[QQ(v)] for v in f], (N, 1), QQ), elements=tuple(elements),
                     name=f"random {N}-DOF structure")


frequencies = st.fractions(min_value=Fraction(1, 4), max_value=3, max_denominator=16).map(_q)


@st.composite
def modifications(draw, structure):
    """(elements, property): a random nonempty subset of elements, stiffness or mass."""
    from antires_sym.methods.modification import Modification

    nums = [e.number for e in structure.elements]
    chosen = tuple(sorted(draw(st.lists(st.sampled_from(nums), min_size=1, max_size=min(2, len(nums)),
                                        unique=True))))
    with_mass = [n for n in chosen if any(v != 0 for row in structure.element(n).mass.to_list() for v in row)]
    prop = draw(st.sampled_from(("stiffness", "mass"))) if len(with_mass) == len(chosen) else "stiffness"
    return Modification(chosen, prop)


@st.composite
def appendants(draw, structure, max_n=3):
    """A random Appendant: SPD M_A, K_A of size 1..max_n, 1..n boundary DOF on distinct host DOF."""
    n = draw(st.integers(1, max_n))
    K = draw(psd(n))
    M = draw(psd(n))
    Kl, Ml = K.to_list(), M.to_list()
    for i in range(n):
        Kl[i][i] += _q(draw(positive))
        Ml[i][i] += _q(draw(positive))
    nb = draw(st.integers(1, min(n, structure.N)))
    locs = draw(st.lists(st.integers(1, n), min_size=nb, max_size=nb, unique=True))
    hosts = draw(st.lists(st.integers(1, structure.N), min_size=nb, max_size=nb, unique=True))
    props = (("k", QQ(1)), ("m", QQ(1)))  # K_A, M_A as given: scaled as a whole by beta
    return Appendant(DomainMatrix(Ml, (n, n), QQ), DomainMatrix(Kl, (n, n), QQ), tuple(zip(locs, hosts)),
                     name="random appendant", properties=props)
