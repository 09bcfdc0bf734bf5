"""The engines: how g_k(alpha) and Delta(alpha) are computed, exactly or in floating point.

Exact engines over QQ: :mod:`~antires_sym.engines.rank` (the rank factorization D = C F they all start
from), :mod:`~antires_sym.engines.leverrier` (Faddeev-LeVerrier on the small
(I + alpha G) system, paper Eqs. 12-17), :mod:`~antires_sym.engines.banded` (exact banded solves of
Z(w)) and :mod:`~antires_sym.engines.multimodular` (the same polynomials modulo many primes, rebuilt by
CRT and rational reconstruction; its per-prime elimination optionally compiled by numba,
:mod:`~antires_sym.engines._modp_numba`).  Float routes, which share no code with the exact ones they check:
:mod:`~antires_sym.engines.numeric` (direct solves of the modified system), :mod:`~antires_sym.engines.pencil`
(a bordered eigenvalue pencil) and :mod:`~antires_sym.engines.sparse` (one sparse LU for large models).
Method 1 (:mod:`antires_sym.methods.modification`) sits on top of them and chooses among them by
their estimates (``engine_estimates``); nothing here imports :mod:`antires_sym.methods`
(``tests/test_imports.py``).
"""
