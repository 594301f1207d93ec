"""The design card, checked: one-way imports, no private names across modules, short
functions, a thin command line, a docstring on every public name (docs/architecture.md)."""
import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# what each package may import from the project (everything else is third-party)
ALLOWED = {
    "dynamics": set(),
    "runfiles": set(),
    "sweeps": {"runfiles"},
    "meshes": {"runfiles"},
    "fem": {"dynamics", "runfiles", "meshes"},
    "reduced": {"dynamics", "runfiles"},
    "fitting": {"dynamics", "runfiles", "reduced"},
    "reduction": {"dynamics", "runfiles", "meshes", "fem", "reduced", "fitting"},
    "studies": {"dynamics", "runfiles", "sweeps", "meshes", "fem", "reduced", "fitting",
                "reduction"},
}
LONG_FUNCTION_EXEMPT = {("reduced/ensemble.py", "_one")}   # the line-by-line port of RK45
MAX_FUNCTION_LINES = 80


def _modules():
    for package in ALLOWED:
        for path in sorted((ROOT / package).rglob("*.py")):
            yield package, path, ast.parse(path.read_text(), str(path))


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path, tree):
    """(absolute module name, imported names) of every import in the file."""
    here = _module_name(path).split(".")
    package_parts = here if path.name == "__init__.py" else here[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name, []
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package_parts[: len(package_parts) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            yield name, [a.name for a in node.names]


def test_imports_run_one_way_and_take_no_private_names():
    bad = []
    for package, path, tree in _modules():
        own = _module_name(path)
        for name, names in _imports(path, tree):
            top = name.split(".")[0]
            if top in ALLOWED and top != package and top not in ALLOWED[package]:
                bad.append(f"{path.relative_to(ROOT)} imports {name} (upwards)")
            if top in ALLOWED and name != own:
                for n in names:
                    if n.startswith("_") and not n.startswith("__"):
                        bad.append(f"{path.relative_to(ROOT)} imports private {name}.{n}")
    assert not bad, "\n".join(bad)


def test_no_module_import_cycle():
    graph = {}
    for _, path, tree in _modules():
        own = _module_name(path)
        deps = set()
        for name, names in _imports(path, tree):
            if name.split(".")[0] in ALLOWED:
                deps.add(name)
                deps.update(f"{name}.{n}" for n in names)   # from pkg import module
        graph[own] = deps
    graph = {m: {d for d in deps if d in graph and d != m} for m, deps in graph.items()}
    # a package __init__ importing its own submodules is not a cycle
    for m in graph:
        graph[m] = {d for d in graph[m] if not (m.startswith(d + ".") and d in graph)}
    state, cycles = {}, []

    def visit(m, stack):
        state[m] = "open"
        for d in graph[m]:
            if state.get(d) == "open":
                cycles.append(" → ".join(stack[stack.index(d):] + [d]))
            elif d not in state:
                visit(d, stack + [d])
        state[m] = "done"
    for m in graph:
        if m not in state:
            visit(m, [m])
    assert not cycles, "\n".join(cycles)


def test_functions_are_short_and_the_cli_is_thin():
    long = []
    for _, path, tree in _modules():
        rel = path.relative_to(ROOT).as_posix()
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES and (rel, node.name) not in LONG_FUNCTION_EXEMPT:
                    long.append(f"{rel}:{node.lineno} {node.name} has {n} lines")
    assert not long, "\n".join(long)
    assert len((ROOT / "studies" / "cli.py").read_text().splitlines()) <= 150


def _public_without_docstring(tree, rel):
    missing = []

    def walk(body, prefix):
        for node in body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                if node.name.startswith("_"):
                    continue
                if ast.get_docstring(node) is None:
                    missing.append(f"{rel}: {prefix}{node.name}")
                if isinstance(node, ast.ClassDef):
                    walk(node.body, f"{prefix}{node.name}.")
    walk(tree.body, "")
    return missing


def test_every_public_name_has_a_docstring():
    missing = []
    for _, path, tree in _modules():
        rel = path.relative_to(ROOT).as_posix()
        if ast.get_docstring(tree) is None:
            missing.append(f"{rel}: module")
        missing += _public_without_docstring(tree, rel)
    assert not missing, f"{len(missing)} without a docstring:\n" + "\n".join(missing)


MAX_FILE_LINES = 400


def test_files_are_short_and_only_fem_reaches_into_a_simulation():
    long, chains = [], []
    for package, path, _ in _modules():
        rel, text = path.relative_to(ROOT).as_posix(), path.read_text()
        if len(text.splitlines()) > MAX_FILE_LINES:
            long.append(f"{rel}: {len(text.splitlines())} lines")
        if package != "fem" and re.search(r"\.sim\.(plate|ops)\b", text):
            chains.append(rel)
    assert not long, "\n".join(long)
    assert not chains, f"reach through Simulation into plate internals: {chains}"


def test_tests_import_studies_only_where_they_test_it():
    """A test of a lower package checks that package, not a workflow above it."""
    bad = []
    for path in sorted((ROOT / "tests").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith("tests/studies/"):
            continue
        for name, _ in _imports(path, ast.parse(path.read_text(), str(path))):
            if name.split(".")[0] == "studies":
                bad.append(f"{rel} imports {name}")
    assert not bad, "\n".join(bad)


CITED = re.compile(r"(?<![\w/.-])((?:[\w-]+/)*[\w-]+\.py)\b")


def _cited_paths():
    for doc in [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]:
        for match in CITED.finditer(doc.read_text()):
            yield doc.relative_to(ROOT).as_posix(), match.group(1)


def test_every_python_file_the_docs_cite_exists():
    """A path with a folder must exist as written; a bare file name (a package's table
    row) somewhere in the project; NAME.py is a placeholder of the how-to sections."""
    names = {p.name for p in ROOT.rglob("*.py") if ".git" not in p.parts}
    missing = [f"{doc}: {path}" for doc, path in _cited_paths()
               if "NAME" not in path
               and not ((ROOT / path).exists() if "/" in path else path in names)]
    assert not missing, "\n".join(missing)


def test_the_docs_cite_paths_at_all():
    """The check above reads the docs' real citations (a pattern that matched nothing
    would pass any docs)."""
    cited = {path for _, path in _cited_paths()}
    assert {"dynamics/integrators/base.py", "tests/fem/test_modal.py"} <= cited
