"""Write examples/cantilever_frf.uff: "measured" accelerances of examples/cantilever.toml (UFF 58, ASCII).

A test would measure them with accelerometers on the w of nodes 1-4 (UFF nodes 1-4, direction 3, +Z)
and a shaker at node 2 (where an absorber is to go) and at the tip, node 4 (the load).  Here they
are synthesised from the exact model: A/F = -w^2 R at each line w = 2 pi f, written by pyuff with
its 12 significant digits; the lines are 4.5 .. 5.0 Hz with 4.77465 Hz (30 rad/s to 6 digits) among
them.  The tests check that this script reproduces the committed file.

    python examples/make_cantilever_frf.py
"""

import os
import sys

import mpmath

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

from antires_sym.impedance import Receptance  # noqa: E402
from antires_sym.io import load_structure  # noqa: E402
from antires_sym.io.uff import write_uff  # noqa: E402
from antires_sym.rational import as_rational  # noqa: E402

LINES = ["4.5", "4.6", "4.7", "4.77465", "4.8", "4.9", "5.0"]  # Hz
RESPONSES = (1, 3, 5, 7)  # the w DOF of nodes 1..4
REFERENCES = (3, 7)  # node 2 (absorber) and node 4 (tip, the load)


def main(path=None):
    path = path or os.path.join(HERE, "cantilever_frf.uff")
    s = load_structure(os.path.join(HERE, "cantilever.toml"))
    cols = {}
    for f in LINES:
        with mpmath.workdps(30):
            w = as_rational(mpmath.nstr(2 * mpmath.pi * mpmath.mpf(f), 25))
        R = Receptance(s, w).columns(REFERENCES).to_list()
        cols[f] = (w, R)
    fns = []
    for i in RESPONSES:
        for c, j in enumerate(REFERENCES):
            values = [-float(cols[f][1][i - 1][c] * cols[f][0] ** 2) for f in LINES]
            fns.append(((i + 1) // 2, 3, (j + 1) // 2, 3, "accelerance", [float(f) for f in LINES], values))
    write_uff(path, fns)
    return path


if __name__ == "__main__":
    print(main())
