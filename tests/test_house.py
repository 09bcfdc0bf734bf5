"""The house: the package's module-level imports run one way, and a split module's names stay put.

A module-level import cycle makes the import order matter (the second module of the loop sees the first
half-built); a lazy import inside a function is the tool for a call that must go back up.  The check reads the
sources (no import), so it sees every module, also those a test run never imports.
"""

import ast
import importlib
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKAGE = os.path.join(ROOT, "antires_sym")


def _modules():
    """{dotted name: (path, is a package)} of every module of antires_sym."""
    out = {}
    for folder, _, files in os.walk(PACKAGE):
        for f in files:
            if f.endswith(".py"):
                rel = os.path.relpath(os.path.join(folder, f), ROOT)[:-3].replace(os.sep, ".")
                pkg = rel.endswith(".__init__")
                out[rel[: -len(".__init__")] if pkg else rel] = (os.path.join(folder, f), pkg)
    return out


def _top_level(body):
    """The import statements run when a module is imported: at top level and in its if/try blocks."""
    for node in body:
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        elif isinstance(node, (ast.If, ast.Try)):
            for block in (node.body, node.orelse, getattr(node, "finalbody", []),
                          *(h.body for h in getattr(node, "handlers", []))):
                yield from _top_level(block)


def import_graph(modules):
    """{module: modules of antires_sym it imports at module level}."""
    graph = {}
    for name, (path, pkg) in modules.items():
        with open(path, encoding="utf-8") as fh:
            tree = ast.parse(fh.read())
        here = name.split(".") if pkg else name.split(".")[:-1]
        edges = set()
        for node in _top_level(tree.body):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = ".".join(here[: len(here) - node.level + 1] + ([node.module] if node.module else [])) \
                    if node.level else node.module
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
            for t in targets:
                while t not in modules and "." in t:
                    t = t.rsplit(".", 1)[0]
                if t in modules and t != name:
                    edges.add(t)
        graph[name] = edges
    return graph


def cycles(graph):
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_module_level_imports_have_no_cycle():
    found = cycles(import_graph(_modules()))
    assert found == [], f"module-level import cycles: {found} (make one of the imports lazy, inside its function)"


def test_the_cycle_check_sees_a_cycle():
    # the check itself can fail: a loop of three modules, and a relative import resolved to its module
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    graph = import_graph(_modules())
    assert "antires_sym.roots.root" in graph["antires_sym.roots.isolation"]
    assert "antires_sym.hosts.measured" in graph["antires_sym.hosts.modal.host"]


# The modules split into packages (or siblings) in round 3, and names that other modules, the tests, the
# benchmarks or the notebooks import from them: each must stay importable where it was.
SPLIT = {
    "antires_sym.hosts.modal": ["ModalModel", "ModalReceptance", "ModalDOFs", "ModalSensitivity", "Truncation",
                                "modal_candidates", "search", "coupled_structure", "coupled_natural_frequencies",
                                "SQRT_DIGITS", "ALL_ROWS", "_METHOD1"],
    "antires_sym.hosts.measured": ["FRF", "FRFData", "Receptances", "MeasuredDOFs", "MeasuredReceptance",
                                   "data_sensitivity", "several_data_sensitivity", "DataSensitivity",
                                   "LINE_TOLERANCE", "KINDS", "_coupled_derivatives", "_mpc"],
    "antires_sym.response": ["ClassifiedRoot", "RootTable", "DofResponse", "RationalResponse",
                             "ComplexRationalResponse", "CLASSES", "ratio_rows", "horner", "as_points", "_dof_index",
                             "_exact_near_poles", "_poly_latex"],
    "antires_sym.methods.appendant": ["Appendant", "beam", "absorber", "point_mass", "spring", "beam_length",
                                      "boundary_impedance", "combine", "couple", "is_host", "CoupledResponse",
                                      "assemble_coupled", "characteristic_polynomial", "natural_frequencies",
                                      "NaturalFrequency", "lam", "MAX_BEAM_ELEMENTS", "union_boundary", "_designs",
                                      "_node_pairs"],
    "antires_sym.roots": ["Root", "isolate", "isolate_factors", "poly_from_coeffs", "refine", "near", "nearest",
                          "to_flint", "from_flint", "compare", "offset", "rounded", "MAX_DPS", "GUARD_DPS",
                          "MAX_CLUSTER_BITS", "isolation_estimate", "mpmath_polyroots", "_MAX_BITS", "_cluster_bits",
                          "_fmpq_of_arb", "_fmt_rational", "_separated"],
    "antires_sym.sweep": ["LocusPoint", "Locus", "sweep", "sweep_rotor_speed", "frequencies", "ProgressBar",
                          "plot_locus", "BATCH_POINTS", "_Pencil", "_PointHost", "_Restricted", "_batch", "_needed"],
    "antires_sym.cli._common": ["structure", "model_file", "setup", "setup_host", "modes_host", "sensitivities",
                                "rotor_speed", "announce_engine", "announce_solve", "dps_arg", "omega_arg",
                                "positive_arg", "common_options", "model_options", "engine_option", "plot_option",
                                "output_file", "dof_arg", "beam_arg", "appendant_options", "appendants_arg",
                                "frf_options", "split_fields", "MAX_OMEGA_DIGITS", "print_roots", "polynomial_json",
                                "emit", "num", "dof_text", "dof_json", "frf_json", "root_json", "root_value", "ball",
                                "number_text", "measured", "write_plot", "shown_dofs", "Parser", "TEXT_KEYS",
                                "numbers_in"],
}


@pytest.mark.parametrize("module", sorted(SPLIT))
def test_a_split_module_keeps_its_names(module):
    m = importlib.import_module(module)
    missing = [n for n in SPLIT[module] if not hasattr(m, n)]
    assert missing == [], f"{module} no longer has {missing}: re-export them from its __init__ (or face)"
    for n in getattr(m, "__all__", ()):
        assert hasattr(m, n), f"{module}.__all__ names {n}, which it does not have"
