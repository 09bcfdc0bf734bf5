"""Sweeps: every point equals the per-frequency exact roots; the host is solved once per frequency."""

import io
import json
import os

import pytest
from sympy import QQ

from antires_sym import sweep as sweep_mod
from antires_sym.cli import main
from antires_sym.errors import InputError, UnknownDOFError
from antires_sym.methods.appendant import beam
from antires_sym.methods.design import Design, design_appendant
from antires_sym.methods.modification import Modification, antiresonance
from antires_sym.models import helicopter
from antires_sym.sweep import ProgressBar, frequencies, plot_locus, sweep, sweep_rotor_speed

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "examples", "cantilever.toml")


def same(points_roots, reference):
    """Equal certified roots: the same exact factor, the same class, the same decimal text."""
    assert [(str(r.root.factor), r.cls, r.text) for r in points_roots] == \
        [(str(r.root.factor), r.cls, r.text) for r in reference]


def test_method1_sweep_equals_per_frequency_roots(heli):
    mod = Modification((12, 19))
    ws = frequencies("50", "70", 3)
    (locus,) = sweep(heli, mod, 31, ws, dps=12)
    assert [p.w for p in locus.points] == ws and locus.param == "alpha"
    for p, w in zip(locus.points, ws, strict=True):
        same(p.roots, antiresonance(heli, mod, 31, w, dps=12).roots)


def test_method3_sweep_equals_per_frequency_roots(heli):
    b = beam(heli, (29, 30), (37, 38), 4, "3e7", 1)
    (locus,) = sweep(heli, Design(b), 33, ["55", "60"], dps=10)
    assert locus.param == "beta"
    for p in locus.points:
        same(p.roots, design_appendant(heli, b, 33, p.w, dps=10).roots)


def test_host_solved_once_per_frequency(heli, monkeypatch):
    made = []
    real = sweep_mod.routes.Receptance

    class Counting(real):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            made.append(self)

    monkeypatch.setattr(sweep_mod.routes, "Receptance", Counting)
    designs = [Modification((12, 19)), Modification((12,), "mass"), Design(beam(heli, (29, 30), (37, 38), 4, "3e7", 1))]
    loci = sweep(heli, designs, [31, 35], ["58", "60", "62"], dps=8)
    assert len(loci) == 6 and len(made) == 3  # one host per frequency, shared by 3 designs x 2 DOF
    touched = {25, 26, 27, 28, 39, 40, 41, 42} | {29, 30, 37, 38}
    assert all(rc.solves == 1 + len(touched) for rc in made)  # f and each column once
    (ref,) = sweep(heli, designs[1], 35, ["60"], dps=8)
    same(loci[3].points[1].roots, ref.points[0].roots)  # (design 1, DOF 35) at w = 60


def test_host_resonance_is_a_note(heli):
    (locus,) = sweep(heli, Modification((12, 19)), 31, ["30", "60"], dps=8)  # 30 rad/s: the rotor's flap mode
    assert locus.points[0].roots == () and locus.points[0].note.startswith("host resonance")
    assert locus.points[1].realizable


def test_rotor_speed_sweep(heli):
    (locus,) = sweep_rotor_speed(helicopter, Modification((12, 19)), 31, ["30"], harmonic=2, dps=10)
    assert locus.variable == "Omega" and locus.points[0].w == 60
    same(locus.points[0].roots, antiresonance(heli, Modification((12, 19)), 31, 60, dps=10).roots)
    with pytest.raises(InputError, match="harmonic"):
        sweep_rotor_speed(helicopter, Modification((12, 19)), 31, ["30"], harmonic=0)


def test_table_json_plot(heli):
    (locus,) = sweep(heli, Modification((12, 19)), 31, ["55", "60"], dps=8)
    t = locus.table()
    assert "-0.76025257" in t and "2 cancelled" in t
    d = json.loads(json.dumps(locus.to_dict()))
    assert d["points"][1]["w"]["text"] == "60" and d["points"][1]["realizable"][-1]["text"] == "-0.76025257"
    ax = plot_locus(locus)
    labels = [ln.get_label() for ln in ax.get_lines()]
    assert "realizable antiresonance" in labels
    x, y = next(ln for ln in ax.get_lines() if ln.get_label() == "realizable antiresonance").get_data()
    assert list(x) == [55.0, 55.0, 60.0, 60.0] and y[-1] == pytest.approx(-0.76025257, abs=1e-8)


def test_progress_bar_and_frequencies(monkeypatch):
    monkeypatch.setenv("ANTIRES_PROGRESS_INTERVAL", "0")  # a line at every point (antires_sym.progress)
    buf = io.StringIO()
    bar = ProgressBar(buf, label="sweep", unit="points")
    for i in range(1, 6):
        bar(i, 5, f"w = {i}")
    lines = buf.getvalue().splitlines()
    assert lines[0].startswith("antires sweep: 1/5 points, 20 %, ") and lines[0].endswith("left (w = 1)")
    assert lines[-1].startswith("antires sweep: 5/5 points, done in ")
    assert len(lines) == 5 and "\r" not in buf.getvalue()  # not a terminal: plain lines
    assert frequencies("1", "2", 3) == [1, frequencies("3/2", "3/2", 1)[0], 2]
    with pytest.raises(InputError, match="upwards"):
        frequencies(2, 1, 3)


def test_cli_sweep(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("ANTIRES_PROGRESS_INTERVAL", "0")  # progress lines at every point (stderr is no terminal)
    png = str(tmp_path / "locus.png")
    status = main(["sweep", "--elements", "12", "19", "--dof", "31", "--omega-range", "55", "60", "--points", "2",
                   "--dps", "8", "--json", "--plot", png, "--no-progress"])
    out, err = capsys.readouterr()
    assert status == 0 and os.path.getsize(png) > 0
    d = json.loads(out)
    assert d["parameter"] == "alpha" and [p["w"]["text"] for p in d["points"]] == ["55", "60"]
    status = main(["sweep", "--model", EXAMPLE, "--elements", "2", "3", "--dof", "7", "--omega-range", "40", "60",
                   "--points", "3", "--dps", "8", "--progress"])
    out, err = capsys.readouterr()
    assert status == 0 and "cantilever" in out and "antires sweep: 3/3 points, done in" in err
    assert main(["sweep", "--elements", "12", "--beam", "29,30:37,38", "--dof", "31", "--omega-range", "1", "2"]) == 2
    assert main(["sweep", "--model", EXAMPLE, "--elements", "2", "--dof", "7", "--rotor-speed-range", "1", "2"]) == 2
    assert "no rotor speed" in capsys.readouterr().err
    assert main(["sweep", "--model", EXAMPLE, "--elements", "2", "--dof", "7", "--omega-range", "40", "60",
                 "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err


def test_cli_rotor_speed_sweep(capsys):
    status = main(["sweep", "--elements", "12", "19", "--dof", "31", "--rotor-speed-range", "30", "32",
                   "--points", "2", "--harmonic", "2", "--dps", "8", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert status == 0 and d["variable"] == "Omega" and d["harmonic"] == 2
    assert [(p["Omega"]["exact"], p["w"]["exact"]) for p in d["points"]] == [("30", "60"), ("32", "64")]
    assert d["points"][0]["realizable"][-1]["text"] == "-0.76025257"


# -- the pencil route, the executor ------------------------------------------------------------

def roots_of(locus):
    return [([(str(r.root.factor), r.cls, r.text, r.root.multiplicity) for r in p.roots], p.note, p.x, p.w)
            for p in locus.points]


@pytest.mark.parametrize("make", [lambda s: Modification((12, 19)), lambda s: Modification((13, 18), "mass"),
                                  lambda s: Design(beam(s, (29, 30), (37, 38), 2, "3e7", 1))])
def test_pencil_route_equals_a_solve_per_point(heli, make):
    d = make(heli)
    ws = ["30", "55", "60", "241/4"]  # 30 rad/s: the host resonates (the rotor's flap mode)
    dofs = [31, 33] + ([45] if isinstance(d, Design) else [])  # 45: the beam's first interior w
    by_pencil = sweep(heli, d, dofs, ws, dps=10, route="pencil")
    by_solve = sweep(heli, d, dofs, ws, dps=10, route="solve")
    assert [roots_of(a) for a in by_pencil] == [roots_of(b) for b in by_solve]
    assert by_pencil[0].points[0].note.startswith("host resonance") and by_pencil[0].points[2].realizable


def test_rotor_speed_pencil_equals_a_structure_per_speed():
    d = Modification((12, 19))
    Os = ["29", "30", "61/2"]
    (a,) = sweep_rotor_speed(helicopter, d, 31, Os, dps=10, route="pencil")
    (b,) = sweep_rotor_speed(helicopter, d, 31, Os, dps=10, route="solve")
    assert roots_of(a) == roots_of(b) and a.points[1].w == 60


def test_route_choice_and_bad_dofs(heli, monkeypatch):
    from antires_sym.io import load_structure

    made = []
    real = sweep_mod.routes._Pencil

    class Counting(real):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            made.append(self)

    monkeypatch.setattr(sweep_mod.routes, "_Pencil", Counting)
    s = load_structure(EXAMPLE)  # 8 DOF
    sweep(s, Modification((2,)), 7, frequencies("40", "60", 2 * 9), dps=6)
    assert made == []                                 # 18 points of an 8-DOF model: a solve per point
    (a,) = sweep(s, Modification((2,)), 7, frequencies("40", "60", 2 * 9 + 1), dps=6)
    assert len(made) == 1 and made[0].rows == (1, 2, 3, 4, 7)  # only the rows needed: element 2's and DOF 7
    (b,) = sweep(s, Modification((2,)), 7, frequencies("40", "60", 2 * 9 + 1), dps=6, route="solve")
    assert roots_of(a) == roots_of(b)
    with pytest.raises(UnknownDOFError, match="DOF 45 is not a DOF of 44-DOF"):
        sweep(heli, Modification((12, 19)), 45, ["60"])
    with pytest.raises(InputError, match="route"):
        sweep(heli, Modification((12, 19)), 31, ["60"], route="fast")


def test_sweep_on_the_local_workers_equals_serial(heli):
    ds = [Modification((12, 19)), Design(beam(heli, (29, 30), (37, 38), 2, "3e7", 1))]
    ws = frequencies("58", "62", 5)
    serial = sweep(heli, ds, [31, 35], ws, dps=8)
    pooled = sweep(heli, ds, [31, 35], ws, dps=8, workers=2, batch_size=2)
    assert [roots_of(a) for a in pooled] == [roots_of(b) for b in serial]


def test_interrupted_sweep_keeps_the_points_finished(heli):
    from antires_sym.executor import Interrupted

    seen = []

    def progress(i, n, text):
        seen.append(i)
        if i == 3:
            raise KeyboardInterrupt

    with pytest.raises(Interrupted) as info:
        sweep(heli, Modification((12, 19)), 31, frequencies("55", "60", 6), dps=6, progress=progress,
              batch_size=1)
    (locus,) = info.value.loci
    assert [p.x for p in locus.points] == frequencies("55", "60", 6)[:3]


def test_cli_sweep_interrupted_prints_the_points_finished(capsys, monkeypatch):
    real, calls = sweep_mod.driver._batch, []

    def interrupted(ctx, indices):
        calls.append(indices)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(ctx, indices)

    monkeypatch.setattr(sweep_mod.driver, "_batch", interrupted)
    assert main(["sweep", "--elements", "12", "19", "--dof", "31", "--omega-range", "55", "60", "--points", "6",
                 "--dps", "8", "--json"]) == 130
    out, err = capsys.readouterr()
    d = json.loads(out)
    assert not d["complete"] and [p["w"]["text"] for p in d["points"]] == ["55", "56"]
    assert "interrupted: 2 of 6 points finished" in err


def test_cli_sweep_workers_and_scheduler_reach_the_executor(capsys, monkeypatch):
    from antires_sym import executor

    seen, real = [], executor.run

    def recording(fn, ctx, batches, *, workers=0, scheduler=None, **kw):
        seen.append((workers, scheduler, len(batches)))
        return real(fn, ctx, batches, workers=0, **kw)

    monkeypatch.setattr(executor, "run", recording)
    base = ["sweep", "--elements", "12", "19", "--dof", "31", "--omega-range", "55", "60", "--points", "3",
            "--dps", "8", "--json"]
    outs = []
    for extra in ([], ["--workers", "3"], ["--scheduler", "tcp://10.0.0.1:8786"]):
        assert main(base + extra) == 0
        outs.append(json.loads(capsys.readouterr().out))
    # serially one point a batch; on Dask BATCH_POINTS points a batch
    assert seen == [(0, None, 3), (3, None, 1), (0, "tcp://10.0.0.1:8786", 1)]
    assert outs[0] == outs[1] == outs[2]
    assert main(base + ["--workers", "-1"]) == 2 and "--workers: must be an integer >= 0" in capsys.readouterr().err
    assert main(base + ["--workers", "2", "--scheduler", "tcp://10.0.0.1:8786"]) == 2


def test_sweep_progress_has_an_eta(heli):
    seen = []
    sweep(heli, Modification((12, 19)), 31, ["59", "60", "61"], dps=6, progress=lambda i, n, t: seen.append(t))
    assert seen[0].startswith("w = 59.0  ETA ") and seen[-1] == "w = 61.0  ETA 0 s"


def test_pencil_point_host_gives_the_same_polynomials(heli):
    """Method 1 from the pencil's entries over one denominator (scaled_columns) is the response of a solve:
    the same Delta and g_k (==), not only the same roots; Method 3 reads the reduced fractions."""
    w = QQ(5246, 87)
    for d in (Modification((12, 19)), Modification((13, 18), "mass"), Design(beam(heli, (29, 30), (37, 38), 2,
                                                                                   "3e7", 1))):
        need = sweep_mod._needed(heli, [d], w)
        rows, cols = sorted({31, 33} | set(need)), sorted(set(need))
        pencil = sweep_mod._Pencil(heli.K, heli.M, heli.f, rows, cols, "Z")
        view = sweep_mod._Restricted(heli, rows)
        Y, c = pencil.at(w * w)
        host = sweep_mod._PointHost(view, w, cols, Y, c)
        cq, x0, Rm = host.scaled_columns([view.pos[k] for k in cols])
        assert x0 * (1 / cq) == host.response() and Rm * (1 / cq) == host.columns([view.pos[k] for k in cols])
        by_pencil = view.design(d).response(view, w, receptance=host)
        by_solve = d.response(heli, w)
        assert by_pencil.Delta == by_solve.Delta
        for k in (31, 33):
            assert by_pencil[view.number(k)].g == by_solve[k].g, (d, k)


def test_cli_sweep_honours_max_seconds(capsys):
    """--max-seconds was ignored by sweep (2000 points ran 21 s with a limit of 3 s): it stops between
    points, shows the points finished and exits 2 naming the limit."""
    status = main(["sweep", "--elements", "12,19", "--dof", "31", "--omega-range", "50:70", "--points", "5000",
                   "--max-seconds", "0.5", "--quiet"])
    out, err = capsys.readouterr()
    assert status == 2 and "stopped at --max-seconds" in err and "beyond the limit of 0.5 s" in err
    shown = [ln for ln in out.splitlines() if ln.startswith("  5")]
    assert 0 < len(shown) < 5000 and "[INTERRUPTED: the points finished so far]" in out


def test_a_points_own_size_limit_is_its_error_not_a_stop(heli, monkeypatch):
    # was: any WorkLimitError in a point was taken for --max-seconds: the points before it shown as a stopped sweep
    from antires_sym.errors import WorkLimitError
    from antires_sym.sweep import driver

    def refuse(ctx, payload):
        raise WorkLimitError("the point's receptance: 9 MB, over the limit")

    monkeypatch.setattr(driver, "_batch", refuse)
    with pytest.raises(WorkLimitError, match="over the limit") as info:
        sweep(heli, Modification((12, 19)), 31, frequencies("58", "62", 3), dps=8)
    assert not hasattr(info.value, "loci") and not hasattr(info.value, "points")
