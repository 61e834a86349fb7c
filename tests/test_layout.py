"""The house: imports run one way, CLI modules stay in their room, every package says what it holds."""

from __future__ import annotations

import ast
import importlib
import pkgutil
import runpy
from collections import defaultdict
from pathlib import Path

COMMANDS = "jawport.commands"
CLI = "jawport.cli"
GROUND = "jawport.ground"
REPOSITORY = Path(__file__).resolve().parents[1]


def installed_packages() -> list[str]:
    """``jawport`` and the design's top-level folders installed under it (setup.py's ``FOLDERS``)."""
    link_tree = runpy.run_path(str(REPOSITORY / "scripts" / "link_tree.py"))
    return sorted(link_tree["package_folders"](REPOSITORY / "setup.py"))


def jawport_modules() -> dict[str, Path]:
    """Every module of the installed package, by dotted name, with its file: those in ``jawport/``
    and those of every remapped folder (``porting/``, ``joints/``, ``fmu/``, ...)."""
    found = {}
    for package in installed_packages():
        module = importlib.import_module(package)
        found[package] = Path(module.__file__)
        for info in pkgutil.walk_packages(module.__path__, package + "."):
            found[info.name] = Path(importlib.util.find_spec(info.name).origin)
    return found


def test_the_house_tests_see_every_room():
    """The remapped folders' modules are in the graph the tests below check, not only ``jawport/``'s."""
    modules = jawport_modules()
    rooms = {name.split(".")[1] for name in modules if name.count(".") >= 1}
    assert {"porting", "joints", "fmu", "inverse", "models", "ground", "report"} <= rooms
    assert len(modules) > 200


def imported_modules(path: Path, known: set[str]) -> set[str]:
    """Modules of jawport that ``path`` imports anywhere (module level or inside functions)."""
    imported = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f"{node.module}.{alias.name}" for alias in node.names]
            imported |= {n for n in names if n in known} or ({node.module} & known)
        elif isinstance(node, ast.Import):
            imported |= {alias.name for alias in node.names if alias.name in known}
    return imported


def import_graph() -> dict[str, set[str]]:
    modules = jawport_modules()
    return {name: imported_modules(path, set(modules)) - {name} for name, path in modules.items()}


def package_of(module: str, modules: dict[str, set[str]]) -> str:
    """The package a module lives in (a package is its own); the modules directly in ``jawport/``
    (errors, staging, cli, ...) are nodes of their own, apart from the API in ``jawport/__init__``."""
    if any(other.startswith(module + ".") for other in modules):
        return module
    parent = module.rsplit(".", 1)[0]
    return module if parent == "jawport" else parent


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a list of nodes, or None (iterative depth-first search)."""
    state: dict[str, int] = {}
    for start in sorted(graph):
        if state.get(start):
            continue
        stack, path = [(start, iter(sorted(graph[start])))], [start]
        state[start] = 1
        while stack:
            node, children = stack[-1]
            child = next(children, None)
            if child is None:
                state[node] = 2
                stack.pop()
                path.pop()
            elif state.get(child) == 1:
                return path[path.index(child):] + [child]
            elif not state.get(child):
                state[child] = 1
                stack.append((child, iter(sorted(graph.get(child, ())))))
                path.append(child)
    return None


def test_no_module_imports_itself_back_through_others():
    assert find_cycle(import_graph()) is None


def test_packages_import_one_way():
    graph = import_graph()
    packages: dict[str, set[str]] = defaultdict(set)
    for module, imports in graph.items():
        source = package_of(module, graph)
        packages[source] |= {package_of(m, graph) for m in imports} - {source}
    assert find_cycle(dict(packages)) is None


def test_only_the_command_line_imports_command_modules():
    offenders = {module: sorted(i for i in imports if i.startswith(COMMANDS))
                 for module, imports in import_graph().items()
                 if not module.startswith(COMMANDS) and module != CLI}
    assert {m: i for m, i in offenders.items() if i} == {}


def test_the_ground_room_imports_no_other_room():
    """errors, limits, staging, signals, terminal, compiler: under every other room, above none."""
    graph = import_graph()
    ground = {module for module in graph if module == GROUND or module.startswith(GROUND + ".")}
    assert len(ground) >= 10
    assert {m: sorted(imports - ground) for m, imports in graph.items() if m in ground and imports - ground} == {}


def test_every_room_but_the_entry_points_stands_on_the_ground_not_on_the_top():
    """Nothing below the entry points imports them: the API, the command line and the engine
    registry are imported by the entry points, the report, the sweep and the validation only."""
    top = {"jawport.api", CLI, "jawport.engines"}
    above = ("jawport.api", "jawport.cli", "jawport.commands", "jawport.engines", "jawport.report", "jawport.sweep",
             "jawport.validation", "jawport.__main__", "jawport")
    offenders = {module: sorted(imports & top) for module, imports in import_graph().items()
                 if imports & top and not any(module == a or module.startswith(a + ".") for a in above)}
    assert offenders == {}


def test_every_package_says_what_it_holds():
    modules = jawport_modules()
    packages = [name for name, path in modules.items() if path.name == "__init__.py"]
    undocumented = [name for name in packages
                    if len((ast.get_docstring(ast.parse(modules[name].read_text())) or "").split()) < 12]
    assert undocumented == []


def test_the_link_tree_spells_every_installed_module_for_static_tools(tmp_path):
    """scripts/link_tree.py: a path-based finder (what mypy, pyright or an IDE use) finds every module of
    every remapped folder under its ``jawport.*`` name, and reaches the repository's own file."""
    import importlib.machinery

    repository = REPOSITORY
    link_tree = runpy.run_path(str(repository / "scripts" / "link_tree.py"))
    tree = link_tree["build_link_tree"](tmp_path)
    folders = {folder: package for package, folder in link_tree["package_folders"](repository / "setup.py").items()}
    checked = 0
    for folder, package in folders.items():
        for source in (repository / folder).rglob("*.py"):
            parts = source.relative_to(repository / folder).with_suffix("").parts
            name = ".".join([package, *parts]).removesuffix(".__init__")
            *parent, leaf = name.split(".")
            spec = importlib.machinery.PathFinder.find_spec(leaf, [str(tmp_path.joinpath(*parent))])
            assert spec is not None and Path(spec.origin).resolve() == source.resolve(), name
            checked += 1
    assert checked > 150 and tree == tmp_path / "jawport"


def test_ci_runs_ruff_and_mypy_before_the_tests():
    """``.ci/run`` gates on ``make lint`` (ruff, then mypy through the link tree) before ``make test``."""
    commands = [line.strip() for line in (REPOSITORY / ".ci" / "run").read_text().splitlines()]
    makefile = (REPOSITORY / "Makefile").read_text()
    assert "make lint" in commands and commands.index("make lint") < commands.index("make test")
    assert "-m ruff check ." in makefile and "-m mypy" in makefile and "scripts/link_tree.py" in makefile


def test_the_fmus_c_folder_holds_only_what_an_fmu_ships():
    """The shipped package data of ``fmu/c`` is the FMU's sources; the test drivers live in ``tests/c``
    and the benchmark host in ``benchmarks/c``."""
    from importlib import resources

    from jawport.fmu.c_source import COMMON_FILES
    from jawport.fmu.tmj_models import FMU_TMJ_MODELS

    shipped = {entry.name for entry in resources.files("jawport.fmu").joinpath("c").iterdir() if entry.is_file()}
    used = set(COMMON_FILES) | {name for model in FMU_TMJ_MODELS.values() for name in model.c_files}
    assert shipped == used


TMJ_PACKAGE = ("jawport.joints", "jawport.porting.ported.tmj")
TMJ_CLASSES = {"TwoDofTmj", "SaloonTmj", "ArtisynthTmj", "DartPort", "DartSaloon"}


def _names(node: ast.AST) -> set[str]:
    return ({n.id for n in ast.walk(node) if isinstance(n, ast.Name)}
            | {n.attr for n in ast.walk(node) if isinstance(n, ast.Attribute)})


def tmj_kind_tests(tree: ast.AST, kinds: set[str]) -> list[ast.AST]:
    """The tests of which TMJ a value is: ``isinstance`` against a TMJ (or kind-specific DART port)
    class, ``==``/``!=`` against a kind's name or a TMJ's ``variant``/``tmj_kind``, membership in the
    saloon ``VARIANTS``."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "isinstance":
            if len(node.args) == 2 and _names(node.args[1]) & TMJ_CLASSES:
                found.append(node)
        elif isinstance(node, ast.Compare):
            operands = [node.left, *node.comparators]
            named = any(isinstance(o, ast.Constant) and o.value in kinds for o in operands)
            named |= any(isinstance(o, ast.Attribute) and o.attr in ("tmj_kind", "variant") for o in operands)
            named |= any("DEFAULT_TMJ" in _names(o) for o in operands)
            equality = any(isinstance(op, (ast.Eq, ast.NotEq)) for op in node.ops)
            variants = any(isinstance(op, (ast.In, ast.NotIn)) for op in node.ops) and any(
                "VARIANTS" in _names(o) for o in node.comparators)
            if (named and equality) or variants:
                found.append(node)
    return found


def test_tmj_kind_tests_catch_the_forms_they_name():
    kinds = {"two-dof", "saloon"}
    caught = ['isinstance(tmj, SaloonTmj)', 'isinstance(m, (DartPort, X))', 'tmj.kind == "two-dof"',
              'k.tmj_kind != other', 'saloon.variant == x', 'kind in VARIANTS', 'args.tmj != DEFAULT_TMJ',
              '(a.tmj, b) != (DEFAULT_TMJ, c)']
    passed = ['kind in TMJ_KINDS', 'self.kind == "uniform"', 'isinstance(x, dict)', 'name == "saloon_x"']
    assert [len(tmj_kind_tests(ast.parse(c), kinds)) for c in caught] == [1] * len(caught)
    assert [len(tmj_kind_tests(ast.parse(c), kinds)) for c in passed] == [0] * len(passed)


def test_only_the_tmj_package_tells_tmj_kinds_apart():
    """Outside the joints and the one place a kind's name becomes its joint, a layer hands the TMJ a
    visitor (:mod:`jawport.joints.kinds`) instead of testing which kind it holds."""
    from jawport.porting.ported.tmj import TMJ_KINDS

    offenders = {}
    for name, path in jawport_modules().items():
        if name.startswith(TMJ_PACKAGE):
            continue
        found = tmj_kind_tests(ast.parse(path.read_text(encoding="utf-8")), set(TMJ_KINDS))
        if found:
            offenders[name] = [f"{node.lineno}: {ast.unparse(node)}" for node in found]
    assert offenders == {}
