"""plots: the figures hold the engine's numbers (lines, markers, bars), and no global state changes.

Content, not pixels: each test reads the data back from the returned Axes.
"""

import subprocess
import sys

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure
from structures import chain
from sympy import QQ

from antires_sym import plots
from antires_sym.engines import numeric
from antires_sym.errors import InputError, UnknownDOFError
from antires_sym.methods.design import reduction
from antires_sym.methods.modification import Modification, antiresonance
from antires_sym.models import helicopter


@pytest.fixture(autouse=True)
def rcparams_unchanged():
    """Every plot leaves matplotlib's global configuration as it found it."""
    before = dict(matplotlib.rcParams)
    yield
    after = dict(matplotlib.rcParams)
    assert {k: v for k, v in after.items() if before.get(k) != v} == {}


def line(ax, label):
    (found,) = [ln for ln in ax.lines if ln.get_label() == label]
    return found


def marker_xs(ax, prefix):
    return sorted(x for ln in ax.lines if ln.get_label().startswith(prefix) for x in ln.get_xdata())


def gid_xs(ax, gid):
    return sorted(int(x) for ln in ax.lines if ln.get_gid() == gid for x in ln.get_xdata())


def test_engine_does_not_import_matplotlib():
    code = ("import sys, antires_sym, antires_sym.cli, antires_sym.methods.design, antires_sym.paper; "
            "sys.exit('matplotlib' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


def test_importing_the_plots_does_not_import_matplotlib():
    # was: plots.py imported matplotlib.lines and matplotlib.patches at import time (~0.4 s); now the first
    # figure drawn does
    code = ("import sys, antires_sym.plots, antires_sym.plots.paper, antires_sym.plots.poles, "
            "antires_sym.plots.plane, antires_sym.plots.ranking; from antires_sym.plots import root_locus; "
            "sys.exit('matplotlib' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


def test_every_name_of_the_package_and_its_families():
    # the split into one module per figure family keeps every public name at antires_sym.plots
    from antires_sym.plots import dofs, frequency, paper, parameter, plane, poles, ranking

    assert plots.paper_figures is paper.paper_figures and plots.root_locus is poles.root_locus
    assert plots.frequency_response is frequency.frequency_response and plots.locus is plane.locus
    assert plots.parameter_response is parameter.parameter_response and plots.search_ranking is ranking.search_ranking
    assert plots.response_vs_dof is dofs.response_vs_dof
    assert all(hasattr(plots, n) for n in plots.__all__)


def test_response_vs_dof_amplitudes_and_marks():
    orig = [QQ(1), QQ(-2), QQ(3), QQ(-1, 2)]
    mod = [QQ(2), QQ(0), QQ(-1), QQ(1, 4)]
    ax = plots.response_vs_dof(orig, mod, dofs=(1, 2, 3, 4), antiresonant=(2,), labels=("a", "b"))
    assert isinstance(ax.figure, Figure)
    assert list(line(ax, "a").get_xdata()) == [1, 2, 3, 4]
    assert list(line(ax, "a").get_ydata()) == [1.0, 2.0, 3.0, 0.5]
    assert list(line(ax, "b").get_ydata()) == [2.0, 0.0, 1.0, 0.25]
    assert gid_xs(ax, "antiresonant") == [2]
    assert [t.get_text() for t in ax.texts] == ["DOF 2"]


def test_response_vs_dof_draws_on_a_given_axes_and_checks_dofs():
    fig = Figure()
    ax0 = fig.add_subplot()
    assert plots.response_vs_dof([1, 2], dofs=(1, 2), ax=ax0) is ax0
    with pytest.raises(UnknownDOFError, match="DOF 3"):
        plots.response_vs_dof([1, 2], dofs=(1, 3))
    with pytest.raises(UnknownDOFError, match="antiresonant DOF 5"):
        plots.response_vs_dof([1, 2], dofs=(1, 2), antiresonant=(5,))


def test_amplitude_of_complex_entries():
    from sympy import QQ_I
    ax = plots.response_vs_dof([QQ_I(3, 4), 1j, -2.5], dofs=(1, 2, 3))
    assert list(ax.lines[0].get_ydata()) == [5.0, 1.0, 2.5]


def test_percent_reduction_bars_and_colours():
    red = reduction([QQ(2), QQ(1), QQ(0), QQ(4)], [QQ(1), QQ(3, 2), QQ(0), QQ(4)], (1, 2, 3, 4))
    ax = plots.percent_reduction(red)
    bars = [(b.get_x() + b.get_width() / 2, b.get_height()) for b in ax.patches]
    assert bars == [(1.0, 50.0), (2.0, -50.0), (4.0, 0.0)]
    colours = [matplotlib.colors.to_hex(b.get_facecolor()) for b in ax.patches]
    assert colours == [plots.COLORS["reduced"], plots.COLORS["increased"], plots.COLORS["reduced"]]
    texts = [t.get_text() for t in ax.texts]
    assert "0/0" in texts and "-50.0 %" in texts  # DOF 3 has no percentage; the increase is written


@pytest.fixture(scope="module")
def small():
    """Three masses; the spring between masses 2 and 3 (element 3) is the design variable.

    At w = 20 rad/s, x_2 = 0 at alpha = 1/3 and Delta = 0 at alpha = -7/15.
    """
    return chain(["1000", "400", "300"], ["2", "1", "1"])


def test_parameter_response_marks_roots_and_poles(small):
    a = antiresonance(small, Modification((3,), "stiffness"), 2, 20, dps=15)
    ax = plots.parameter_response(a, 2, lo=-3, hi=5)
    full = a.full
    expect_anti = sorted(float(r.value) for r in a.roots if r.cls == "antiresonance" and -3 <= r.value <= 5)
    assert expect_anti and marker_xs(ax, "antiresonance") == pytest.approx(expect_anti, rel=1e-14)
    poles = sorted(float(p.value) for p in full.poles(15) if p.root.is_real and -3 <= p.value <= 5)
    pole_lines = sorted(ln.get_xdata()[0] for ln in ax.lines if ln.get_linestyle() == "--")
    assert poles and pole_lines == pytest.approx(poles, rel=1e-14)
    (span,) = [p for p in ax.patches if p.get_label().startswith("realizable")]
    # alpha > -1 shaded (axvspan gives a Rectangle from matplotlib 3.9 on, a Polygon before)
    left = span.get_x() if hasattr(span, "get_x") else np.min(np.asarray(span.get_xy())[:, 0])
    assert left == pytest.approx(-1.0)
    # the curve is |x_1(alpha)|: compare with direct solves of the modified system (the oracle)
    curve = line(ax, "|x_2|")
    p, y = np.asarray(curve.get_xdata()), np.asarray(curve.get_ydata())
    pick = np.isfinite(y) & (y > 1e-3 * np.nanmedian(y)) & (y < 1e3 * np.nanmedian(y))
    for alpha, amp in list(zip(p[pick], y[pick], strict=True))[::150]:
        direct = abs(numeric.response(small, (3,), "stiffness", 20, alpha)[1])
        # float Horner on degree-1 polynomials vs an LU solve of a 3 x 3 system: both near eps
        assert amp == pytest.approx(direct, rel=1e-9)
    # the dip at each antiresonance is drawn deep, and the line is broken at the poles
    for r in expect_anti:
        near = np.abs(p - r) < 1e-6
        assert np.nanmin(y[near]) < 1e-5 * np.nanmedian(y)
    assert np.isnan(y).sum() == len(poles)


def test_parameter_response_fig6(heli):
    a = antiresonance(heli, Modification((12, 19)), 31, 60, dps=15)
    ax = plots.parameter_response(a.full, 31)
    assert marker_xs(ax, "antiresonance") == pytest.approx([-0.993563110972529, -0.760252574311495], rel=1e-13)
    assert marker_xs(ax, "cancelled") == pytest.approx([-0.986835397855137], rel=1e-13)  # -1.469 is off the axis
    assert ax.get_yscale() == "log"
    assert ax.get_xlim()[0] < -1 < 0 < ax.get_xlim()[1]


def test_parameter_response_identically_zero(heli):
    ax = plots.parameter_response(Modification((12, 19)).response(heli, 60), 34)
    assert "≡ 0" in ax.texts[0].get_text()


def test_frequency_response_two_dof_closed_form():
    # load on DOF 1: x_1 = (k2 - w^2 m2) / det, an antiresonance at w^2 = k2 / m2 = 400
    s = chain(["1000", "400"], ["2", "1"])
    ax = plots.frequency_response([("two masses", s)], 1, lo=1, hi=100, w=None)
    assert marker_xs(ax, "two masses: antiresonance") == pytest.approx([20.0], rel=1e-10)
    # resonances: det(K - w^2 M) = 2 w^4 - 2200 w^2 + 400000 = 0
    lam = np.sort(np.roots([2, -2200, 400000]))
    assert marker_xs(ax, "two masses: resonance") == pytest.approx(list(np.sqrt(lam)), rel=1e-10)
    curve = line(ax, "two masses")
    w, y = np.asarray(curve.get_xdata()), np.asarray(curve.get_ydata())
    ok = np.isfinite(y)
    det = 2 * w[ok] ** 4 - 2200 * w[ok] ** 2 + 400000
    exact = np.abs((400 - w[ok] ** 2) / det)
    # a float solve of Z(w) x = f has |error| <~ eps cond(Z(w)) ||x||, and cond grows without
    # bound at the resonances the sweep passes close to (x_2 = 400 / det bounds ||x|| with x_1)
    K, M = np.array([[1400.0, -400.0], [-400.0, 400.0]]), np.diag([2.0, 1.0])
    cond = np.array([np.linalg.cond(K - x * x * M) for x in w[ok]])
    norm = np.maximum(exact, np.abs(400 / det))
    assert np.all(np.abs(y[ok] - exact) <= 100 * np.finfo(float).eps * cond * norm)
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    with pytest.raises(InputError):
        plots.frequency_response(s, 1, lo=0)


def test_resonances_shown_only_when_the_mode_is_seen(heli):
    # the symmetric load excites no antisymmetric mode, and DOF 34 (the rotation at the middle) sees none
    all_w = plots.resonances(heli, 1, 150)
    seen31 = plots.resonances(heli, 1, 150, dof=31)
    assert set(np.round(seen31, 6)) < set(np.round(all_w, 6))
    assert len(plots.resonances(heli, 1, 150, dof=34)) == 0


@pytest.fixture(scope="module")
def paper():
    return plots.paper_figures(dps=15)


def test_paper_figures_names(paper):
    assert set(paper) == {"fig5", "fig6", "fig7", "fig8", "fig6_alpha", "fig7_beta", "fig8_beta",
                          "fig6_frf", "fig7_frf", "fig8_frf"}
    assert all(isinstance(f, Figure) for f in paper.values())


def test_paper_fig5_one_increase_at_dof_33(paper):
    (ax,) = paper["fig5"].axes
    bars = {round(b.get_x() + b.get_width() / 2): b.get_height() for b in ax.patches}
    assert sorted(bars) == [k for k in range(23, 45) if k != 34]  # DOF 34: zero before and after
    assert [k for k, h in bars.items() if h < 0] == [33]
    assert 5 < min(h for h in bars.values() if h > 0) < 6 and 56 < max(bars.values()) < 58


@pytest.mark.parametrize("key, marked", [("fig6", [31, 35]), ("fig7", [33]), ("fig8", [31, 35])])
def test_paper_response_figures_mark_the_antiresonances(paper, key, marked):
    (ax,) = paper[key].axes
    assert gid_xs(ax, "antiresonant") == marked
    orig, mod = ax.lines[0], ax.lines[1]
    assert list(orig.get_xdata()) == list(range(23, 45))
    y0, y = dict(zip(orig.get_xdata(), orig.get_ydata(), strict=True)), \
        dict(zip(mod.get_xdata(), mod.get_ydata(), strict=True))
    for k in marked:
        assert y[k] < 1e-12 * max(y.values()) and y0[k] > 1e-7
    if key == "fig7":  # "all other DOF below the original"
        assert all(y[k] < y0[k] for k in y if k not in (33, 34))
    if key == "fig6":  # "DOF 23, 27 amplified"
        assert y[23] > y0[23] and y[27] > y0[27]


def test_paper_frf_dips_at_the_design_frequency(paper):
    for key, dof in (("fig6_frf", 31), ("fig7_frf", 33), ("fig8_frf", 35)):
        (ax,) = paper[key].axes
        assert ax.get_ylabel() == f"|x_{dof}(ω)|"
        dips = [ln for ln in ax.lines if ln.get_label().endswith(": antiresonance")]
        original, modified = dips
        assert min(abs(x - 60) for x in modified.get_xdata()) < 1e-6  # the design makes w = 60 a zero
        # the original's nearest zero: 60.95 rad/s for DOF 33 (why Fig. 5's DOF 33 is so sensitive)
        assert min(abs(x - 60) for x in original.get_xdata()) > 0.5


def test_paper_frf_markers_are_the_exact_frequencies(paper):
    # the paper's FRF panels mark the certified roots of x_k (antires zeros), not float ones: the original
    # helicopter's markers equal the exact spectrum of x_k in [10, 150] rad/s (its pencil shared by DOF 31-35)
    from antires_sym import zeros

    s = helicopter(30)
    for key, dof in (("fig6_frf", 31), ("fig7_frf", 33), ("fig8_frf", 35)):
        (ax,) = paper[key].axes
        sp = zeros.response(s, dof, method="dense").spectrum(dps=15, lo=10, hi=150)
        for kind, exact in (("antiresonance", sp.antiresonances), ("resonance", sp.poles),
                            ("cancelled", sp.cancelled)):
            (line,) = [ln for ln in ax.lines if ln.get_label() == f"original: {kind}"]
            assert list(line.get_xdata()) == [float(f) for f in exact], (key, kind)


def test_save_reports_unwritable_paths(tmp_path):
    ax = plots.response_vs_dof([1], dofs=(1,))
    path = plots.save(ax.figure, tmp_path / "x.png")
    assert (tmp_path / "x.png").stat().st_size > 0 and path == tmp_path / "x.png"
    with pytest.raises(InputError, match="cannot write"):
        plots.save(ax.figure, tmp_path / "missing" / "x.png")


# -- the CLI's --plot / --plots ----------------------------------------------------------------

PNG = b"\x89PNG\r\n\x1a\n"


def test_cli_alpha_without_plot_does_not_import_matplotlib():
    code = ("import sys; from antires_sym.cli import main; "
            "status = main(['alpha', '--elements', '12', '19', '--dof', '31', '--dps', '8']); "
            "sys.exit(10 * status + ('matplotlib' in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_cli_alpha_plot(tmp_path, capsys):
    from antires_sym.cli import main

    out = tmp_path / "alpha.png"
    assert main(["alpha", "--elements", "12", "19", "--dof", "31", "--dps", "12", "--plot", str(out)]) == 0
    text, err = capsys.readouterr()
    assert out.read_bytes()[:8] == PNG and f"wrote {out}" in err
    # the factored form prints the leading coefficient (flint's factor() gives the content instead)
    dr = Modification((12, 19)).response(__import__("antires_sym").helicopter(), 60)[31]
    lc = float(dr.numerator.LC())
    assert f"g_31 / gcd = {lc:.5e}".replace("e-0", "e-") in text
    assert "gcd(g, Delta) = 1.0 * (1.44966 + 2.45584 a + 1.0 a^2)" in text


def test_cli_beta_and_attach_plot(tmp_path, capsys):
    from antires_sym.cli import main

    b, t = tmp_path / "beta.png", tmp_path / "attach.png"
    assert main(["beta", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "1", "--dof", "33", "--dps", "10",
                 "--plot", str(b)]) == 0
    assert main(["attach", "--beam", "29,30:37,38", "--EI", "3e7", "--mass", "0.5", "--plot", str(t)]) == 0
    assert b.read_bytes()[:8] == PNG and t.read_bytes()[:8] == PNG
    assert main(["alpha", "--elements", "12", "19", "--dof", "31", "--plot", str(tmp_path / "no" / "x.png")]) == 2
    err = capsys.readouterr().err
    assert "cannot write" in err and "does not exist" in err  # refused at parse time, before any work


def test_cli_paper_plots(tmp_path, capsys):
    from antires_sym.cli import main

    d = tmp_path / "figs"
    assert main(["paper", "--dps", "15", "--json", "--plots", str(d)]) == 0
    out, err = capsys.readouterr()
    assert __import__("json").loads(out)["examples"]  # stdout stays one JSON object
    names = sorted(p.name for p in d.iterdir())
    assert names == sorted(f"{n}.png" for n in ("fig5", "fig6", "fig7", "fig8", "fig6_alpha", "fig7_beta",
                                                  "fig8_beta", "fig6_frf", "fig7_frf", "fig8_frf"))
    assert all((d / n).read_bytes()[:8] == PNG for n in names)
    assert "wrote 10 figures" in err
    assert __import__("gc").get_freeze_count() == 0  # the objects frozen for the work were handed back


def test_paper_command_freezes_the_imports_and_hands_them_back():
    # `antires paper` keeps the imported modules' objects out of the cyclic collector while it works (gc.freeze:
    # three full collections went through them again, 0.15-0.2 s of CPU) and unfreezes them at the end, also after
    # an error; a process that froze objects itself is left as it is
    import gc

    from antires_sym.cli.paper import _frozen

    assert gc.get_freeze_count() == 0
    with _frozen() as freeze:
        frozen = gc.get_freeze_count()
        assert frozen > 1000
        freeze()
        assert gc.get_freeze_count() >= frozen
    assert gc.get_freeze_count() == 0
    with pytest.raises(InputError), _frozen():
        raise InputError("the work failed")
    assert gc.get_freeze_count() == 0
    gc.freeze()
    try:
        mine = gc.get_freeze_count()
        with _frozen() as freeze:
            freeze()
            assert gc.get_freeze_count() == mine
        assert gc.get_freeze_count() == mine
    finally:
        gc.unfreeze()


def test_readme_shows_the_figure_and_links_every_notebook():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text()
    assert "](docs/fig6.png)" in readme
    png = (root / "docs" / "fig6.png").read_bytes()
    assert png[:8] == PNG and len(png) < 100_000
    for nb in sorted((root / "notebooks").glob("*.ipynb")):
        assert f"](notebooks/{nb.name})" in readme


def test_parameter_response_damped_marks_the_least_amplitude():
    from antires_sym.methods.damped import minimize_amplitude
    from antires_sym.models import helicopter

    r = Modification((12, 19)).response(helicopter(damping=True), 60)
    ax = plots.parameter_response(r, 31)
    best = minimize_amplitude(r, 31, dps=15)
    assert gid_xs_float(ax, "minimum") == pytest.approx([float(best.value)], rel=1e-14)
    curve = line(ax, "|x_31| (damped)")
    y = np.asarray(curve.get_ydata())
    assert np.all(np.isfinite(y)) and y.min() < 1e-4 * np.median(y)  # damping leaves this fuselage zero exact


def gid_xs_float(ax, gid):
    return sorted(float(x) for ln in ax.lines if ln.get_gid() == gid for x in ln.get_xdata())


def test_design_and_coupled_figures(heli):
    from antires_sym.impedance import Receptance
    from antires_sym.methods.appendant import beam, couple

    a = antiresonance(heli, Modification((12, 19)), 31, 60, dps=15)
    fig = plots.design_figure(a)
    left, right = fig.axes
    assert marker_xs(left, "antiresonance") == pytest.approx([-0.993563110972529, -0.760252574311495], rel=1e-13)
    assert gid_xs(right, "antiresonant") == [31, 35]
    c = couple(Receptance(heli, 60), [beam(heli, (29, 30), (37, 38), 4, "3e7", "0.5")])
    left, right = plots.coupled_figure(c).axes
    assert [round(b.get_x() + b.get_width() / 2) for b in right.patches if b.get_height() < 0] == [33]
    assert list(left.lines[1].get_ydata()) == pytest.approx([abs(float(c.x[k - 1])) for k in range(23, 45)])


def test_figures_show_themselves_without_pyplot():
    """A Figure (and Axes) made here has _repr_png_, so Jupyter shows it with no magic; pyplot is not imported."""
    import os
    from pathlib import Path

    code = ("import sys\nfrom structures import chain\nfrom antires_sym import plots\n"
            "ax = plots.frequency_response(chain(['1000', '400'], ['2', '1']), 1, lo=1, hi=100)\n"
            "assert ax._repr_png_()[:8] == b'\\x89PNG\\r\\n\\x1a\\n'\n"
            "assert ax.figure._repr_png_()[:4] == b'\\x89PNG'\n"
            "assert 'matplotlib.pyplot' not in sys.modules\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__file__).parent), *sys.path])}
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
    assert isinstance(plots.Figure(), Figure)


def test_frequency_response_has_no_built_in_defaults():
    """No w = 60 line unless asked, a range from the model's own frequencies, legends only list what is drawn."""
    s = chain(["1000", "400"], ["2", "1"])
    ax = plots.frequency_response(s, 1)
    assert not [ln for ln in ax.lines if ln.get_label().startswith("ω =")]
    lam = np.sort(np.roots([2, -2200, 400000]))
    lo, hi = ax.get_xlim()
    assert lo < np.sqrt(lam[0]) and np.sqrt(lam[-1]) < hi and hi < 1000
    ax = plots.frequency_response(s, 1, w=30)
    assert [ln.get_label() for ln in ax.lines if ln.get_label().startswith("ω =")] == ["ω = 30 rad/s"]
    # DOF 2 of the two masses has no antiresonance: the legend does not list one
    ax = plots.frequency_response(s, 2, lo=1, hi=100)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "antiresonance (x_k = 0)" not in labels and "resonance (peak of x_k)" in labels
    assert not any("damped" in t for t in labels)


def test_undamped_zeros_off_the_axis_are_not_damped_zeros():
    """Notebook 03's cantilever with its absorber: x_11 has a complex pair of zeros (lambda = 9107 +- 4602j,
    Re w = 98.3 rad/s) that are no dip of an undamped structure; they were drawn as "damped zero"."""
    from antires_sym.methods.appendant import absorber, assemble_coupled
    from antires_sym.models.chain import beam_chain

    s = assemble_coupled(beam_chain(6, EI1="1.5e6", L=4, m0=1, load="uniform"), [absorber(5, k="2e4", m="10")])
    ax = plots.frequency_response(s, 11, lo=2, hi=300)
    assert not gid_xs(ax, "damped zero")
    assert not any("damped" in t.get_text() for t in ax.get_legend().get_texts())


def test_search_ranking_and_spectrum_plots():
    from antires_sym.models.chain import beam_chain
    from antires_sym.search import candidates, search
    from antires_sym.zeros import response

    s = beam_chain(3)
    found = search(s, candidates(s, max_size=1), [5], [30], dps=10)
    ax = found.plot(top=4)
    assert len(ax.patches) == min(4, len(found.ranked()))
    sp = response(s, 5).spectrum(dps=10, hi=500)
    ax = sp.plot()
    assert sorted(x for ln in ax.lines for x in ln.get_xdata()) == pytest.approx(
        sorted(float(f.w) for f in sp.antiresonances + sp.poles + sp.cancelled), rel=1e-12)


def test_rotor_sweep_title_names_the_range_and_fits():
    from dataclasses import replace

    from antires_sym.models.chain import beam_chain
    from antires_sym.sweep import sweep_rotor_speed

    base = beam_chain(3)

    def factory(Omega):
        return replace(base, name=f"a long descriptive name of the rotor model of this test (Omega={Omega} rad/s)")

    (L,) = sweep_rotor_speed(factory, Modification((2,)), 5, [14, 15, 16], dps=10, route="solve")
    title = L.plot().get_title()
    assert "Omega=14" not in title and "Omega = 14..16 rad/s" in title.replace("\n", " ")
    assert max(len(t) for t in title.split("\n")) <= 90


def test_float_matrices_are_those_of_sympy_to_the_bit():
    # the fast conversion (p / q of Python ints) gives the correctly rounded float of every entry, as
    # np.array(A.to_Matrix(), dtype=float) does: big rationals, negative ones, ZZ and QQ domains
    from sympy import ZZ
    from sympy.polys.matrices import DomainMatrix

    from antires_sym.plots.frequency import _float_array

    big = QQ(10**40 + 7, 3 * 10**39 + 1)
    for A in (DomainMatrix([[big, QQ(-1, 3)], [QQ(2, 7), QQ(-(10**30 + 1), 10**29)]], (2, 2), QQ),
              DomainMatrix([[ZZ(3), ZZ(-(10**20 + 1))]], (1, 2), ZZ),
              helicopter().K):
        old = np.array(A.to_Matrix(), dtype=float)
        assert np.array_equal(_float_array(A), old) and _float_array(A).dtype == old.dtype


def test_shared_renderer_writes_the_same_bytes(tmp_path):
    # the paper's figures share one Agg renderer (text sizes measured once); the files are unchanged
    def two():
        a = plots.response_vs_dof([1, -2, 3], [1, 0, 1], dofs=(1, 2, 3), antiresonant=(2,), title="a")
        b = plots.percent_reduction(reduction([QQ(2), QQ(1)], [QQ(1), QQ(3, 2)], (1, 2)), title="b")
        return [a.figure, b.figure]

    def three():  # and titles of several lines, other sizes and fonts, Unicode, rotated text, mathtext
        ax = plots.response_vs_dof([1, -2, 3], [1, 0, 1], dofs=(1, 2, 3), title="Fig. 6 — α = −0.76\n"
                                   "computed: β × 3e7 … 10⁻⁵\npaper: $x_{31} = 0$")
        ax.text(2, 1, "a note", fontsize=13, rotation=30, family="monospace", fontweight="bold")
        return [*two(), ax.figure]

    separate, shared = three(), plots._renderer.share_renderer(three())
    for i, (f, g) in enumerate(zip(separate, shared)):
        for dpi in (60, 110):
            f.savefig(tmp_path / f"a{i}.png", dpi=dpi)
            g.savefig(tmp_path / f"b{i}.png", dpi=dpi)
            assert (tmp_path / f"a{i}.png").read_bytes() == (tmp_path / f"b{i}.png").read_bytes(), (i, dpi)
    renderer = shared[0].canvas.renderer  # the one the last files were drawn with, at 110 dpi
    assert renderer is shared[1].canvas.renderer is shared[2].canvas.renderer and renderer.dpi == 110
    assert shared[0].canvas.get_renderer() is shared[1].canvas.get_renderer() is not renderer  # 100 dpi: another
    if plots._renderer._mirrors_matplotlib():  # the texts' layouts and the fonts' metrics were kept, and reused
        assert len(renderer._heights) >= 3 and len(renderer._layouts) >= 10
        assert type(renderer).draw_text is not type(renderer).__mro__[1].draw_text


def test_shared_renderer_is_matplotlibs_own_outside_the_versions_it_mirrors(monkeypatch):
    from matplotlib.backends.backend_agg import RendererAgg

    monkeypatch.setattr(plots._renderer, "_MIRRORED", ((0, 0), (0, 1)))
    monkeypatch.setattr(plots._renderer, "_RENDERER", [])
    (fig,) = plots._renderer.share_renderer([plots.response_vs_dof([1, 2], [2, 1], dofs=(1, 2)).figure])
    assert type(fig.canvas.get_renderer()) is RendererAgg


def test_log_tick_labels_are_plain_text_with_matplotlibs_numbers():
    # was: mathtext labels ($\mathdefault{10^{-5}}$), parsed and set box by box (a fifth of the paper's drawing
    # time); now the same labels of the same ticks as plain text with superscript digits
    from matplotlib.ticker import LogFormatterSciNotation

    from antires_sym.plots._base import _plain_text, log_formatter

    assert [_plain_text(t) for t in (r"$\mathdefault{10^{-5}}$", r"$\mathdefault{10^{12}}$", r"$\mathdefault{0}$",
                                     r"$\mathdefault{2\times10^{-3}}$", r"$\mathdefault{-10^{0}}$", "", "20")] == \
        ["10⁻⁵", "10¹²", "0", "2×10⁻³", "−10⁰", "", "20"]
    plain, tex = log_formatter(labelOnlyBase=False), LogFormatterSciNotation(labelOnlyBase=False)
    ax = Figure().add_subplot()
    ax.set_yscale("log")
    ax.set_ylim(1e-3, 1e-1)
    for f in (plain, tex):
        f.set_axis(ax.yaxis)
        f.set_locs([1e-3, 2e-3, 1e-2, 5e-2, 1e-1])
    xs = [1e-3, 2e-3, 3e-3, 1e-2, 5e-2, 1e-1]
    assert [plain(x) for x in xs] == [_plain_text(tex(x)) for x in xs] and plain(1e-2) == "10⁻²"


def test_plots_on_log_axes_use_no_mathtext():
    x = Modification((12, 19)).response(helicopter(), 60)
    ax = plots.parameter_response(x, 31)
    fig = ax.figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert labels and not any("$" in t for t in labels) and "10⁻⁵" in labels


def test_frf_in_blocks_is_one_batched_solve_to_the_bit(monkeypatch):
    # the curve is solved a block of frequencies at a time (was: one array of samples x N x N, 12 GB for
    # N = 1000 and 1500 samples); each frequency's solve is the same, whatever the block
    from antires_sym.plots import frequency

    s = helicopter(damping=True)
    w = np.geomspace(10, 150, 97)
    K, M, C, f = frequency._float_matrices(s)
    for CC in (None, C):
        monkeypatch.setattr(frequency, "_FRF_BLOCK", 1 << 40)
        whole = frequency._frf(K, M, CC, f, 30, w)
        monkeypatch.setattr(frequency, "_FRF_BLOCK", 7 * 44 * 44)  # blocks of 7 frequencies, the last one short
        assert np.array_equal(frequency._frf(K, M, CC, f, 30, w), whole) and len(whole) == 97


def test_frf_shared_between_dof_is_the_same_to_the_bit():
    # the paper's original helicopter is drawn for DOF 31, 33 and 35: x(w) solved for one DOF is kept (by w) and
    # reused for the next; the values are those of solving every curve alone, to the bit, damped or not
    from antires_sym.plots import frequency

    s = helicopter(damping=True)
    K, M, C, f = frequency._float_matrices(s)
    w1, w2 = np.geomspace(10, 150, 97), np.concatenate([np.geomspace(10, 150, 97)[::3], [31.5, 60.25]])
    for CC in (None, C):
        solved = {}
        for k, w in ((30, w1), (32, w2), (34, w1)):
            alone = frequency._frf(K, M, CC, f, k, w)
            assert np.array_equal(frequency._frf(K, M, CC, f, k, w, solved), alone) and alone.dtype == \
                (complex if CC is not None else float)
        assert len(solved) == 97 + 2  # only the two new frequencies were solved for the second DOF


def test_frequency_response_shares_its_work_without_changing_the_figure(tmp_path):
    # pencils={}: the exact pencil, the float matrices and the solved x(w) of each structure are kept for the next
    # figure; the second figure drawn with them is the same file, byte for byte, as one drawn alone
    heli = helicopter()
    shared = {}
    plots.frequency_response(heli, 31, lo=10, hi=150, pencils=shared)
    assert {k[0] for k in shared if isinstance(k, tuple)} == {"float matrices", "x(w)"}
    a = plots.frequency_response(heli, 33, lo=10, hi=150, pencils=shared).figure
    b = plots.frequency_response(heli, 33, lo=10, hi=150).figure
    for fig, name in ((a, "a.png"), (b, "b.png")):
        fig.savefig(tmp_path / name, dpi=50)
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()


def test_fixed_ticks_draw_the_same_bytes_and_make_no_tick_outside_the_view(tmp_path):
    # the paper's figures are written with fixed tick locators and formatters (plots._base.fix_ticks: the ticks
    # matplotlib would draw, labelled as it would, computed once instead of at each of ~9 measures a figure); the
    # files are byte for byte those of the automatic tickers: log axes with minor labels (a frequency response
    # over 1.2 decades), a log design curve, a linear axis whose formatter writes an offset (1e-5), bars
    from matplotlib.ticker import FixedLocator

    from antires_sym.plots._base import fix_ticks

    heli = helicopter()
    x = Modification((12, 19)).response(heli, 60)

    def build():
        a = plots.frequency_response(heli, 31, lo=10, hi=150, samples=200)
        b = plots.parameter_response(x, 31)
        c = plots.response_vs_dof([1e-5, 3e-5, 2e-5], [1.5e-5, 0, 2.5e-5], dofs=(1, 2, 3), antiresonant=(2,),
                                  title="c")
        d = plots.percent_reduction(reduction([QQ(2), QQ(1)], [QQ(1), QQ(3, 2)], (1, 2)), title="d")
        return [ax.figure for ax in (a, b, c, d)]

    auto, fixed = build(), [fix_ticks(f) for f in build()]
    for i, (f, g) in enumerate(zip(auto, fixed)):
        f.savefig(tmp_path / f"a{i}.png", dpi=60)
        g.savefig(tmp_path / f"b{i}.png", dpi=60)
        assert (tmp_path / f"a{i}.png").read_bytes() == (tmp_path / f"b{i}.png").read_bytes(), i
    frf, frf_auto = fixed[0].axes[0].xaxis, auto[0].axes[0].xaxis
    assert isinstance(frf.get_minor_locator(), FixedLocator) and isinstance(frf.get_major_locator(), FixedLocator)
    assert [t.get_text() for t in frf.get_minorticklabels()][:3] == ["20", "30", "40"]
    assert all(10 <= t <= 150 for t in frf.get_minorticklocs())
    assert len(frf.minorTicks) == 8 < len(frf_auto.minorTicks)  # 20 ... 90 made; the whole decades' 24 not
    offset = fixed[2].axes[0].yaxis.offsetText.get_text()
    assert offset and offset == auto[2].axes[0].yaxis.offsetText.get_text()
