"""antires search: candidates, results equal to independent runs, executors, resume, bad input."""

import json
import os
import subprocess
import sys
import time

import mpmath
import pytest

from antires_sym import executor
from antires_sym.cli import main
from antires_sym.errors import (
    InputError,
    MissingDependencyError,
    NotSupportedError,
    UnknownDOFError,
    UnknownElementError,
)
from antires_sym.io import load_structure
from antires_sym.methods.design import design_appendant
from antires_sym.methods.modification import antiresonance
from antires_sym.models.chain import beam_chain
from antires_sym.search import (
    Bases,
    Row,
    candidates,
    element_range,
    evaluate_batch,
    mirrors,
    search,
)
from antires_sym.sensitivity import sensitivity
from antires_sym.spillover import Guard

ROOT = os.path.join(os.path.dirname(__file__), "..")
EXAMPLE = os.path.join(ROOT, "examples", "cantilever.toml")


@pytest.fixture(scope="module")
def cantilever():
    return load_structure(EXAMPLE)


@pytest.fixture(scope="module")
def small(cantilever):
    """Every kind of candidate on the cantilever: Method 1 pairs, beams, masses, springs, absorbers."""
    cands = candidates(cantilever, max_size=2, elements=(2, 3, 4, 5, 6), appendants=("beam", "mass", "spring",
                                                                                      "absorber"),
                       bases=Bases(EI="1e6", m0="0.5", n_elements=2, span=8, spring="2e4", absorber=(900, 1)))
    return cands, search(cantilever, cands, dofs=[3, 7], ws=["40", "60"], dps=12)


def test_candidates_of_the_helicopter(heli):
    cands = candidates(heli, max_size=2)
    # 21 elements have a stiffness (20 beams, the hub spring), 20 a mass: C(21,1)+C(21,2) + C(20,1)+C(20,2)
    assert len(cands) == 21 + 210 + 20 + 190
    assert [c.index for c in cands] == list(range(len(cands)))
    assert cands[0].name == "stiffness of element 1" and cands[1].name == "mass of element 1"
    assert {c.elements for c in cands if c.property == "mass"} >= {(12, 19)}
    assert not any(21 in c.elements for c in cands if c.property == "mass")
    assert len({(c.elements, c.property) for c in cands}) == len(cands)


def test_mirror_pairs(heli):
    m = mirrors(heli)
    assert {e: m[e] for e in range(11, 21)} == {11: 20, 12: 19, 13: 18, 14: 17, 15: 16, 16: 15, 17: 14,
                                                18: 13, 19: 12, 20: 11}
    assert m[1] == 10 and m[5] == 6 and 21 not in m  # the rotor about the hub; the spring has no mirror
    cands = candidates(heli, max_size=2, elements=element_range(heli, "11-15"), properties=("stiffness",),
                       pairs_symmetric=True)
    assert [c.elements for c in cands][:5] == [(11, 20), (12, 19), (13, 18), (14, 17), (15, 16)]
    assert len(cands) == 5 + 10 and all(len(c.elements) in (2, 4) for c in cands)
    free = beam_chain(4, clamped=False)  # 4 equal elements: 1 <-> 4, 2 <-> 3
    assert mirrors(free) == {1: 4, 4: 1, 2: 3, 3: 2}
    tapered = beam_chain(4, clamped=False, EI2="1e5")  # EI1 + EI2 xi is not its own mirror image
    assert mirrors(tapered) == {}


def test_appendant_candidates(cantilever):
    cands = candidates(cantilever, elements=(2, 3, 4), method1=False, appendants=("beam", "mass"),
                       bases=Bases(span=8))
    names = [c.name for c in cands]
    # nodes (1,2), (3,4), (5,6), (7,8) of elements 2-4: beams of 4 and 8 ft; masses on the w DOF
    assert names == ["beam 1,2:3,4", "beam 1,2:5,6", "beam 3,4:5,6", "beam 3,4:7,8", "beam 5,6:7,8",
                     "point mass on DOF 1", "point mass on DOF 3", "point mass on DOF 5", "point mass on DOF 7"]


def test_search_equals_independent_runs(cantilever, small):
    """Every row equals Method 1 / Method 3 run candidate by candidate, and the sensitivity and the margin
    their own modules' results."""
    cands, res = small
    kinds = {c.kind for c in cands}
    assert kinds == {"modification", "beam", "mass", "spring", "absorber"}
    guard = Guard(cantilever)
    checked = 0
    for c in cands:
        d = c.design(cantilever)
        for w in ("40", "60"):
            for k in (3, 7):
                rows = [r for r in res.rows if r.candidate == c.index and r.dof == k and r.w == w]
                if c.kind == "modification":
                    a = antiresonance(cantilever, d, k, w, dps=12)
                else:
                    a = design_appendant(cantilever, d.appendant, k, w, dps=12)
                expect = [(x.text.replace(" ", "") if not x.root.is_real else x.text, x.cls) for x in a.roots]
                assert [(r.value, r.cls) for r in rows if r.root is not None] == expect, (c.name, w, k)
                if not expect:
                    assert len(rows) == 1 and rows[0].note in ("no root", "identically zero")
                good = [r for r in rows if r.cls == "antiresonance"]
                sens = [x for x in sensitivity(cantilever, d, w, k, dps=12, response=a.full, roots=a.roots)
                        if x.root.cls == "antiresonance"]
                for r, (root, designed), sx in zip(good, a.designs, sens, strict=True):
                    assert r.designed == _designed(designed, 12)
                    # two certified balls of dp/dw: the decimal texts agree within the radii
                    assert abs(mpmath.mpf(r.sensitivity) - sx["w"].value) <= 2 * sx["w"].radius + \
                        abs(sx["w"].value) * mpmath.mpf(10) ** -11
                    (m,) = guard.margins([d], [root], [w]).margins
                    assert r.margin == m.percent.str(6, radius=False) and r.resonance == m.nearest.text
                    checked += 1
    assert checked > 50


def _designed(values, dps):
    """The (name, text) pairs of designed_values: Method 1 (element, name, base, value), Method 3 (name, base,
    value)."""
    return tuple((f"{v[1]} of element {v[0]}" if len(v) == 4 else v[0], mpmath.nstr(v[-1], dps)) for v in values)


def test_rows_round_trip_and_files(small):
    cands, res = small
    assert all(Row.from_dict(json.loads(json.dumps(r.to_record()))) == r for r in res.rows)
    assert all(r.to_dict()["value"] is None or isinstance(r.to_dict()["value"]["value"], float) for r in res.rows)
    assert [r.order for r in res.rows] == sorted(r.order for r in res.rows)
    lines = res.to_jsonl().splitlines()
    csv_lines = res.to_csv().splitlines()
    assert len(lines) == len(res.rows) == len(csv_lines) - 1 and csv_lines[0].startswith("point,candidate")


def test_ranking(small):
    _, res = small
    by_change = res.ranked("change")
    assert by_change and all(r.cls == "antiresonance" for r in by_change)
    keys = [abs(mpmath.mpf(r.value)) for r in by_change]
    assert keys == sorted(keys)
    margins = [mpmath.mpf(r.margin) for r in res.ranked("margin")]
    assert margins == sorted(margins, reverse=True)
    sens = [abs(mpmath.mpf(r.sensitivity)) for r in res.ranked("sensitivity") if r.sensitivity != "inf"]
    assert sens == sorted(sens)
    with pytest.raises(InputError, match="unknown ranking"):
        res.ranked("cost")


def test_the_paper_choice_is_found(heli):
    cands = candidates(heli, max_size=1, elements=element_range(heli, "11-15"), properties=("stiffness",),
                       pairs_symmetric=True)
    res = search(heli, cands, dofs=[31], ws=[60], dps=10, margins="float")
    pair = [r for r in res.rows if r.elements == (12, 19) and r.cls == "antiresonance"]
    assert [r.value for r in pair] == ["-0.9935631110", "-0.7602525743"]
    assert pair[1].designed == (("EI1 of element 12", "359621.1385"), ("EI1 of element 19", "359621.1385"))


@pytest.mark.parametrize("margins", ["float"])
def test_serial_equals_the_local_workers(cantilever, margins):
    cands = candidates(cantilever, max_size=2, appendants=("mass", "absorber"), bases=Bases(absorber=(900, 1)))
    kw = dict(dofs=[5, 7], ws=["45", "60"], dps=10, margins=margins, batch_size=3)
    serial = search(cantilever, cands, workers=0, **kw)
    pooled = search(cantilever, cands, workers=2, **kw)
    assert pooled.report.mode == "process pool" and pooled.report.workers == 2
    assert pooled.report.done == serial.report.done == len(range(0, len(cands), 3)) * 2
    assert pooled.rows == serial.rows and pooled.to_csv() == serial.to_csv()


_KILLED = """
import os, signal, sys
sys.path.insert(0, {root!r})
from antires_sym.io import load_structure
from antires_sym.search import candidates, search
s = load_structure({example!r})
done = []
def progress(i, n, text):
    done.append(i)
    if len(done) == 3:
        os.kill(os.getpid(), signal.SIGKILL)  # killed mid-run: no cleanup at all
search(s, candidates(s, max_size=2), dofs=[5, 7], ws=["60"], dps=10, margins="float", batch_size=4,
       out={out!r}, progress=progress)
"""


def test_resume_after_a_killed_run(cantilever, tmp_path):
    out = str(tmp_path / "run")
    proc = subprocess.run([sys.executable, "-c", _KILLED.format(root=ROOT, example=EXAMPLE, out=out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == -9, proc.stderr
    cands = candidates(cantilever, max_size=2)
    kept = set(os.listdir(os.path.join(out, "batches")))
    assert len(kept) == 3 and all(name.endswith(".jsonl") for name in kept)
    assert not any(name.startswith(".") for name in os.listdir(os.path.join(out, "batches")))
    kw = dict(dofs=[5, 7], ws=["60"], dps=10, margins="float", batch_size=4)
    resumed = search(cantilever, cands, out=out, resume=True, **kw)
    assert resumed.report.skipped == 3 and resumed.report.done == resumed.report.total - 3
    fresh = search(cantilever, cands, **kw)
    assert resumed.rows == fresh.rows and resumed.ranked() == fresh.ranked()
    again = search(cantilever, cands, out=out, resume=True, **kw)  # all finished: nothing computed
    assert again.report.done == 0 and again.rows == fresh.rows
    with pytest.raises(InputError, match="different search"):
        search(cantilever, cands, out=out, resume=True, **{**kw, "dps": 11})
    with pytest.raises(InputError, match="already holds a run"):
        search(cantilever, cands, out=out, **kw)


def test_interrupt_keeps_finished_batches(cantilever, tmp_path):
    cands = candidates(cantilever, max_size=2)
    calls = []

    def progress(i, n, text):
        calls.append(i)
        if len(calls) == 2:
            raise KeyboardInterrupt

    out = str(tmp_path / "run")
    with pytest.raises(executor.Interrupted) as info:
        search(cantilever, cands, dofs=[7], ws=["60"], dps=8, margins="none", batch_size=5, out=out,
               progress=progress)
    part = info.value.result
    assert not part.report.complete and part.report.done == 2
    assert {r.candidate for r in part.rows} == set(range(10))
    assert len(os.listdir(os.path.join(out, "batches"))) == 2


def test_bad_input(cantilever, heli):
    with pytest.raises(InputError, match="candidate set is empty"):
        candidates(cantilever, elements=(5,), properties=("mass",))  # the tip spring has no mass
    with pytest.raises(UnknownElementError, match="element range 3-9: 7, 8, 9 are not elements"):
        element_range(cantilever, "3-9")
    with pytest.raises(InputError, match="A-B"):
        element_range(cantilever, "9-3")
    with pytest.raises(UnknownDOFError):
        search(cantilever, candidates(cantilever), dofs=[99], ws=["60"])
    with pytest.raises(InputError, match="unknown appendant"):
        candidates(cantilever, appendants=("rocket",))
    with pytest.raises(InputError, match="empty"):
        search(cantilever, (), dofs=[7], ws=["60"])
    from antires_sym.models import helicopter

    with pytest.raises(NotSupportedError, match="damped"):
        search(helicopter(damping=True), candidates(heli), dofs=[31], ws=["60"])


def test_unreachable_scheduler_fails_fast(cantilever):
    pytest.importorskip("distributed")
    started = time.monotonic()
    with pytest.raises(InputError, match="cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'"):
        search(cantilever, candidates(cantilever), dofs=[7], ws=["60"], scheduler="tcp://127.0.0.1:9")
    assert time.monotonic() - started < 30  # CONNECT_TIMEOUT (5 s) plus Dask's start-up, not a hang


def test_local_workers_need_no_dask(monkeypatch, cantilever):
    # was: without the dask extra, --workers N ran serially (with a note); the local pool is the standard library's
    for name in ("dask", "distributed"):
        monkeypatch.setitem(sys.modules, name, None)  # import dask: ImportError
    res = search(cantilever, candidates(cantilever), dofs=[7], ws=["60"], margins="none", workers=2, batch_size=4)
    assert res.report.mode == "process pool" and res.report.workers == 2 and res.report.complete
    with pytest.raises(MissingDependencyError, match="dask"):
        search(cantilever, candidates(cantilever), dofs=[7], ws=["60"], margins="none",
               scheduler="tcp://127.0.0.1:9")


def _count_receptances(monkeypatch, evaluate_mod):
    """The list of every Receptance the batch code makes from now on (a subclass that records itself)."""
    made = []
    real = evaluate_mod.Receptance

    class Counting(real):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            made.append(self)

    monkeypatch.setattr(evaluate_mod, "Receptance", Counting)
    return made


def test_batch_task_is_one_host_solve(cantilever, monkeypatch):
    import antires_sym.search as search_mod
    import antires_sym.search.evaluate as evaluate_mod

    made = _count_receptances(monkeypatch, evaluate_mod)
    evaluate_mod._HOST.clear()  # (a search clears it at its end; these batches are run here directly)
    cands = candidates(cantilever, max_size=2)
    ctx = search_mod._Context(cantilever, None, cands, (3, 7), search_mod.points(["60"]), 8, None, "none")
    rows = evaluate_batch(ctx, (0, tuple(c.index for c in cands[:6])))
    touched = {d for c in cands[:6] for n in c.elements for d in cantilever.element(n).dofs} | {3, 7}
    assert len(made) == 1 and made[0].solves == 1 + len(touched) == 8  # R f and DOF 1-7: one elimination
    assert {r.candidate for r in rows} == set(range(6))
    evaluate_mod._HOST.clear()


def test_batches_of_a_point_share_its_host_solve(heli, monkeypatch):
    """The next batch at the same w reuses the last batch's host (its columns solved once, its Gram matrix
    formed once) when it has every column needed, and solves only the missing columns otherwise; the rows
    are those of a fresh host per batch (what each batch did before), and a search keeps no host."""
    import antires_sym.search as search_mod
    import antires_sym.search.evaluate as evaluate_mod
    from antires_sym.models.helicopter import FUSELAGE_DOFS

    cands = [c for c in candidates(heli, max_size=2) if c.elements in ((10, 11), (12,), (1, 19), (3, 4))]
    ctx = search_mod._Context(heli, None, tuple(cands), tuple(FUSELAGE_DOFS), search_mod.points(["60"]), 15,
                              None, "none")
    batches = [(0, (cands[0].index, cands[1].index)), (0, (cands[1].index,)), (0, tuple(c.index for c in cands[2:]))]
    fresh = []
    for b in batches:
        evaluate_mod._HOST.clear()
        fresh.append(evaluate_batch(ctx, b))
    made = _count_receptances(monkeypatch, evaluate_mod)
    evaluate_mod._HOST.clear()
    kept = [evaluate_batch(ctx, b) for b in batches]
    assert kept == fresh
    need = [set(FUSELAGE_DOFS) | {d for i in b[1] for n in cands[[c.index for c in cands].index(i)].elements
                                  for d in heli.element(n).dofs} for b in batches]
    assert need[1] <= need[0] and not need[2] <= need[0]  # the second batch reuses, the third grows
    assert len(made) == 1 and made[0].solves == 1 + len(need[0] | need[2])  # each column solved once
    evaluate_mod._HOST.clear()
    search(heli, cands[:1], FUSELAGE_DOFS, ws=["60"], margins="none")
    assert not evaluate_mod._HOST


def test_margins_of_a_candidate_are_one_stacked_check(cantilever, monkeypatch):
    """Every design of a candidate goes to the spill-over guard in one call (one stacked eigensolve), none
    alone; the rows are those of the per-root check (test_search_equals_independent_runs)."""
    import antires_sym.spillover.certified as cert

    many, alone = [], []
    real_many, real_eigh = Guard.margins_many, cert._eigh
    monkeypatch.setattr(Guard, "margins_many", lambda self, g, designs, *a, **k:
                        many.append(len(designs)) or real_many(self, g, designs, *a, **k))
    monkeypatch.setattr(cert, "_eigh", lambda *a: alone.append(1) or real_eigh(*a))
    cands = candidates(cantilever, max_size=1, properties=("stiffness",))[:4]
    res = search(cantilever, cands, [3, 5, 7], ws=["60"], dps=10)
    with_roots = {r.candidate for r in res.rows if r.cls == "antiresonance"}
    distinct = {(r.candidate, r.value) for r in res.rows if r.cls == "antiresonance"}
    assert len(many) == len(with_roots) >= 2 and sum(many) <= len(distinct) and not alone


def test_cli_choices_are_the_modules():
    import antires_sym.cli.search as cli
    import antires_sym.search as mod

    assert (cli.APPENDANTS, cli.RANKS, cli.MARGINS, cli.BATCH_SIZE) == \
        (mod.APPENDANTS, mod.RANKS, mod.MARGINS, mod.BATCH_SIZE)


def test_cli_search(capsys, tmp_path):
    out = str(tmp_path / "out")
    args = ["search", "--model", EXAMPLE, "--dof", "5-7", "--max-size", "2", "--appendants", "mass",
            "--property", "both", "--workers", "0", "--dps", "10", "--top", "3", "--margins", "float"]
    assert main(args + ["--json", "--out", out]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["candidates"] > 20 and d["workers"] == 0 and d["complete"] and len(d["results"]) == 3
    assert [t["dof"] for t in d["targets"]] == [5, 6, 7] and d["targets"][0]["w"]["exact"] == "60"
    first = d["results"][0]
    for key in ("elements", "property", "dof", "w", "value", "class", "designed", "margin", "sensitivity"):
        assert key in first or (key in ("elements", "property") and "appendant" in first)
    assert sorted(os.listdir(out)) == ["batches", "manifest.json", "results.csv", "results.jsonl"]
    rows = [json.loads(line) for line in open(os.path.join(out, "results.jsonl"))]
    assert len(rows) == d["rows"] and sum(r["class"] == "antiresonance" for r in rows) == d["realizable"]
    assert main(args + ["--resume", out]) == 0
    text = capsys.readouterr().out
    assert "ranked by change" in text and "resumed" in text and " 1  " in text
    assert main(args + ["--out", out]) == 2
    assert "already holds a run" in capsys.readouterr().err
    assert main(["search", "--model", EXAMPLE, "--dof", "7", "--elements-from", "3-9", "--workers", "0"]) == 2
    assert "7, 8, 9 are not elements" in capsys.readouterr().err
    assert main(["search", "--dof", "31", "--property", "none", "--workers", "0"]) == 2
    assert "empty" in capsys.readouterr().err
    started = time.monotonic()
    assert main(["search", "--model", EXAMPLE, "--dof", "7", "--scheduler", "tcp://127.0.0.1:9"]) == 2
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err and time.monotonic() - started < 30


def test_rotor_speed_targets():
    """A rotor-speed search (w = 2 Omega, the model rebuilt at each Omega) equals Method 1 on helicopter(Omega)."""
    from antires_sym.models import helicopter

    s = helicopter(29)
    cands = candidates(s, max_size=2, elements=(12, 19), properties=("stiffness",))
    res = search(s, cands, dofs=[31], Omegas=["29", "61/2"], factory=helicopter, harmonic=2, dps=10,
                 margins="none")
    assert [(p.Omega, p.w) for p in res.points] == [(29, 58), (mpq("61/2"), 61)]
    for p in res.points:
        for c in cands:
            a = antiresonance(helicopter(p.Omega), c.design(s), 31, p.w, dps=10)
            rows = [r for r in res.rows if r.point == p.index and r.candidate == c.index]
            assert [(r.value, r.cls) for r in rows] == [(x.text, x.cls) for x in a.roots]
            assert all(r.Omega == str(p.Omega) and r.w == str(p.w) for r in rows)
    with pytest.raises(InputError, match="factory"):
        search(s, cands, dofs=[31], Omegas=["29"])


def mpq(text):
    from sympy import QQ

    return QQ(*map(int, text.split("/")))


def test_progress_has_an_eta(cantilever):
    seen = []
    search(cantilever, candidates(cantilever), dofs=[7], ws=["60"], margins="none", batch_size=2,
           progress=lambda i, n, text: seen.append((i, n, text)))
    assert [i for i, _, _ in seen] == list(range(1, len(seen) + 1)) and seen[-1][0] == seen[-1][1] > 2
    assert all(text.startswith("ETA ") for _, _, text in seen[:-1]) and seen[-1][2] == "ETA 0 s"


def test_cli_interrupted_search_keeps_finished_batches(capsys, tmp_path, interrupt_search):
    """Ctrl-C: the finished batches are printed, written to --out and resumable; exit status 130."""
    disarm = interrupt_search(3)
    out = str(tmp_path / "run")
    args = ["search", "--model", EXAMPLE, "--dof", "7", "--max-size", "2", "--workers", "0", "--batch-size", "4",
            "--margins", "none", "--dps", "8"]
    assert main(args + ["--out", out]) == 130
    text, err = capsys.readouterr()
    assert "[INTERRUPTED: finished batches only]" in text and "2 of " in err and f"--resume {out}" in err
    assert len(os.listdir(os.path.join(out, "batches"))) == 2
    # no partial result file under the final names: the manifest says incomplete, the rows are in batches/
    assert sorted(os.listdir(out)) == ["batches", "manifest.json"]
    assert json.load(open(os.path.join(out, "manifest.json")))["status"] == "incomplete"
    part = [json.loads(line) for name in sorted(os.listdir(os.path.join(out, "batches")))
            for line in list(open(os.path.join(out, "batches", name)))[1:]]  # after each file's header line
    assert {r["candidate"] for r in part} == set(range(8))
    disarm()
    assert main(args + ["--resume", out, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["batches"]["resumed"] == 2 and d["complete"]
    assert main(args + ["--json"]) == 0
    fresh = json.loads(capsys.readouterr().out)
    assert fresh["results"] == d["results"] and fresh["rows"] == d["rows"]
    rows = [json.loads(line) for line in open(os.path.join(out, "results.jsonl"))]
    assert len(rows) == d["rows"] and rows[:len(part)] == part


def test_search_and_sweep_on_an_external_scheduler(capsys):
    """`--scheduler ADDR` (a cluster this process did not start): the same rows as serial runs."""
    distributed = pytest.importorskip("distributed")
    import logging

    search_args = ["search", "--model", EXAMPLE, "--dof", "5", "--dof", "7", "--max-size", "2", "--appendants",
                   "mass", "--margins", "float", "--dps", "10", "--top", "100", "--json"]
    sweep_args = ["sweep", "--elements", "12", "19", "--dof", "31", "--omega-range", "55", "60", "--points", "4",
                  "--dps", "8", "--json"]
    assert main(search_args + ["--workers", "0"]) == 0
    serial = json.loads(capsys.readouterr().out)
    assert main(sweep_args) == 0
    serial_sweep = json.loads(capsys.readouterr().out)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=None,
                                  silence_logs=logging.ERROR) as cluster:  # one worker: start-up costs
        addr = cluster.scheduler_address
        assert main(search_args + ["--scheduler", addr, "--batch-size", "5"]) == 0
        dask = json.loads(capsys.readouterr().out)
        assert main(sweep_args + ["--scheduler", addr]) == 0
        dask_sweep = json.loads(capsys.readouterr().out)
        assert len(cluster.scheduler_info["workers"]) == 1  # the cluster outlives the commands that used it
    assert dask["executor"] == f"scheduler {addr}" and dask["workers"] == 1
    assert dask["batches"]["computed"] == -(-serial["candidates"] // 5)
    for key in ("results", "rows", "realizable", "candidates", "targets"):
        assert dask[key] == serial[key], key
    assert dask_sweep == serial_sweep


def test_max_seconds_stops_a_search_between_batches_and_resume_finishes_it(capsys, tmp_path):
    # a whole search has no estimate in advance: --max-seconds is enforced between batches (work.deadline);
    # the batches finished stay in --out and --resume completes the run, equal to a run without a limit
    out = str(tmp_path / "out")
    args = ["search", "--model", EXAMPLE, "--dof", "5-7", "--max-size", "2", "--workers", "0", "--dps", "10",
            "--batch-size", "1", "--margins", "float", "--json"]
    assert main(args + ["--out", out, "--max-seconds", "1e-6"]) == 2
    err = capsys.readouterr().err
    assert "stopped after" in err and "of CPU time" in err and f"--resume {out}" in err
    kept = os.listdir(os.path.join(out, "batches"))
    assert len(kept) == 1  # the first batch, then the limit
    assert main(args + ["--resume", out]) == 0
    resumed = json.loads(capsys.readouterr().out)
    assert main(args) == 0
    fresh = json.loads(capsys.readouterr().out)
    assert resumed["results"] == fresh["results"] and resumed["complete"]


def test_candidates_share_the_roots_of_their_common_factors(heli, monkeypatch):
    """The roots of an irreducible factor are isolated once per process, whichever candidate's numerator
    has it (element 11 alone and with 10 or 8 share factors and realizable roots on the helicopter), and a
    root's design value is computed once; the rows are those of each candidate evaluated on its own with
    nothing kept."""
    import antires_sym.roots.isolation as iso
    import antires_sym.search as search_mod
    import antires_sym.search.evaluate as evaluate_mod
    from antires_sym.models.helicopter import FUSELAGE_DOFS
    from antires_sym.roots.root import poly_key

    cands = [c for c in candidates(heli, max_size=2, properties=("stiffness",))
             if c.elements in ((11,), (10, 11), (8, 11))]
    ctx = search_mod._Context(heli, None, tuple(cands), tuple(FUSELAGE_DOFS), search_mod.points(["60"]), 15,
                              None, "none")
    alone = []
    for c in cands:
        evaluate_mod._FACTOR_ROOTS.clear()
        alone.extend(evaluate_batch(ctx, (0, (c.index,))))
    isolated, real = [], iso._factor_roots
    monkeypatch.setattr(iso, "_factor_roots", lambda q, dps: isolated.append(poly_key(q)) or real(q, dps))
    valued, real_value = [], evaluate_mod.design_value
    monkeypatch.setattr(evaluate_mod, "design_value", lambda r, *a: valued.append(r) or real_value(r, *a))
    evaluate_mod._FACTOR_ROOTS.clear()
    together = evaluate_batch(ctx, (0, tuple(c.index for c in cands)))
    assert together == alone
    assert len(isolated) == len(set(isolated))  # no factor isolated twice
    assert len(valued) == len({id(r) for r in valued})  # nor a root's design value computed twice
    designs = {(r.candidate, r.value) for r in together if r.cls == "antiresonance"}
    assert len(valued) < len(designs)
    per_candidate = 0
    for c in cands:  # what each candidate alone isolates (its responses' own caches)
        evaluate_mod._FACTOR_ROOTS.clear()
        isolated.clear()
        evaluate_batch(ctx, (0, (c.index,)))
        per_candidate += len(isolated)
    evaluate_mod._FACTOR_ROOTS.clear()
    isolated.clear()
    evaluate_batch(ctx, (0, tuple(c.index for c in cands)))
    assert len(isolated) < per_candidate
    search(heli, cands, FUSELAGE_DOFS, ws=["60"], margins="none")
    assert not evaluate_mod._FACTOR_ROOTS  # nothing kept after a search


def test_response_of_the_target_dofs_only_equals_the_full_response(heli):
    """A search asks Method 1 for its target DOF (``dofs``): their numerators come from one product of
    their rows only, every other DOF's on first access; all of them == the full response's."""
    from antires_sym.methods.modification import Modification
    from antires_sym.models.helicopter import FUSELAGE_DOFS

    mod = Modification((10, 11))
    full = mod.response(heli, 60, engine="dense")
    part = mod.response(heli, 60, engine="dense", dofs=FUSELAGE_DOFS)
    assert part.Delta == full.Delta
    assert [part.g[k - 1] for k in FUSELAGE_DOFS] == [full.g[k - 1] for k in FUSELAGE_DOFS]
    assert part.g[0] == full.g[0]  # a DOF not asked for, alone: its row on access
    assert tuple(part.g) == tuple(full.g)  # the others, together
    with pytest.raises(UnknownDOFError):
        mod.response(heli, 60, engine="dense", dofs=[45])


def test_search_and_sweep_take_one_dof_or_frequency_alone_and_name_a_missing_sequence():
    """`search(s, c, "31", ...)` searched the DOF '3' and '1' ("DOF '3' is not a DOF"), `search(..., ws=60)`,
    `search(s, None, ...)` and `sweep(..., ws=55)` were TypeErrors, `sweep(..., ws=[])` an empty result."""
    from antires_sym.errors import InputError
    from antires_sym.methods.modification import Modification
    from antires_sym.models import helicopter
    from antires_sym.search import candidates, search
    from antires_sym.sweep.driver import sweep

    s = helicopter()
    c = list(candidates(s, elements=(11,), properties=("stiffness",)))
    one = search(s, c, [31], [60], margins="none")
    assert search(s, c, 31, 60, margins="none").rows == search(s, c, 31, "60", margins="none").rows == one.rows
    with pytest.raises(InputError, match="DOF '31' is not"):  # named whole, not as its digit '3'
        search(s, c, "31", [60], margins="none")
    with pytest.raises(InputError, match="candidates must be a sequence"):
        search(s, None, [31], [60], margins="none")
    with pytest.raises(InputError, match="ws must be a sequence"):
        search(s, c, [31], object(), margins="none")
    (alone,) = sweep(s, [Modification((12,))], [31], 55)
    (listed,) = sweep(s, [Modification((12,))], [31], [55])
    assert len(alone.points) == len(listed.points) == 1
    with pytest.raises(InputError, match="no frequency given"):
        sweep(s, [Modification((12,))], [31], [])


def _same_ball(a, b):
    return a.mid() == b.mid() and a.rad() == b.rad()


@pytest.mark.parametrize("elements, prop", [((12, 19), "stiffness"), ((1, 3), "mass"), ((1, 11), "mass")])
def test_dp_dw_of_a_shared_root_from_one_solve_is_each_dofs_own_to_the_bit(heli, elements, prop):
    """dp/dw at a root that several target DOF share (`_WDerivative._ratio_many`: one r x r solve with all
    their right-hand sides) is, ball for ball (midpoint and radius), what each DOF's own solve gives; and
    the texts the rows print are the same."""
    import flint

    from antires_sym.methods.modification import Modification
    from antires_sym.models.helicopter import FUSELAGE_DOFS
    from antires_sym.search.derivative import _tighten, _WDerivative
    from antires_sym.search.evaluate import _BatchHost

    d = Modification(elements, prop)
    m, _ = d.matrix(heli, 60)
    host = _BatchHost(heli, 60, sorted(set(FUSELAGE_DOFS) | set(m)))
    w = host.w  # exact, as a search has it
    resp = d.response(heli, w, receptance=host, dofs=FUSELAGE_DOFS)
    sharing, crs = {}, {}
    for k in FUSELAGE_DOFS:
        for cr in resp[k].roots(15):
            if cr.cls == "antiresonance" and cr.root.multiplicity == 1 and cr.root.exact is None:
                sharing.setdefault(id(cr.root), []).append(k)
                crs[id(cr.root)] = cr
    shared = [i for i, ks in sharing.items() if len(ks) > 1]
    assert shared  # the case the shared solve is for
    alone, together = (_WDerivative(host, d, heli, w, FUSELAGE_DOFS) for _ in range(2))
    prec = int(25 * 3.33) + 64
    for i in shared:
        with flint.ctx.workprec(prec):
            p = _tighten(crs[i].root, 25)
            many = together._ratio_many(sharing[i], p, prec)
            for k, v in zip(sharing[i], many, strict=True):
                assert _same_ball(v, alone._ratio(k, p, prec))
        for k in sharing[i]:
            assert together.at(k, crs[i], resp, 15, share=sharing[i]) == alone.at(k, crs[i], resp, 15)
