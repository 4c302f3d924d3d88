"""The package's layers point down: no module imports one of a higher layer (or of another
package of its own layer), at module level or inside a function."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "brepmatch"

#: from the bottom up; a module may import modules of lower layers, and of its own package
LAYERS = (
    ("brepmatch.vocabulary", "brepmatch.errors"),
    ("brepmatch.settings", "brepmatch.extras"),
    ("brepmatch.threads", "brepmatch.child", "brepmatch.forked", "brepmatch.locking"),
    ("brepmatch.distributed", "brepmatch.kernel"),
    ("brepmatch.loading.reader", "brepmatch.loading.graph", "brepmatch.loading.xt"),
    ("brepmatch.features",),
    ("brepmatch.recognition",),
    ("brepmatch.loading.part", "brepmatch.loading"),
    ("brepmatch.matching",),
    ("brepmatch.inference",),
    ("brepmatch.learning",),
    ("brepmatch.methods",),
    ("brepmatch.pipeline",),
    ("brepmatch.reporting.changes", "brepmatch.reporting.text"),
    ("brepmatch.synthesis", "brepmatch.transfer", "brepmatch.viewing"),
    ("brepmatch.reporting",),
    (
        "brepmatch.evaluation",
        "brepmatch.integrations",
        "brepmatch.service",
        "brepmatch.batch",
        "brepmatch.api",
    ),
    ("brepmatch.cli",),
)


def _layer(module: str) -> tuple[int, str] | None:
    """(layer, the longest prefix naming it) of a module, None for the package itself."""
    best = None
    for k, prefixes in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and (best is None or len(p) > len(best[1])):
                best = (k, p)
    return best


def _module(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return {m for m in out if m.startswith("brepmatch.")}


def _package(prefix: str) -> str:
    return ".".join(prefix.split(".")[:2])


def test_every_module_has_a_layer():
    files = [p for p in SRC.rglob("*.py") if "integrations/freecad" not in p.as_posix()]
    assert [_module(p) for p in files if _module(p) != "brepmatch" and _layer(_module(p)) is None] == []


def test_imports_point_down():
    wrong = []
    for path in SRC.rglob("*.py"):
        if "integrations/freecad" in path.as_posix():  # runs in FreeCAD, imports nothing of ours
            continue
        here = _layer(_module(path))
        if here is None:
            continue
        for target in _imports(path):
            there = _layer(target)
            if there is None:
                continue
            if there[0] > here[0] or (there[0] == here[0] and _package(there[1]) != _package(here[1])):
                wrong.append(f"{_module(path)} imports {target}")
    assert sorted(wrong) == []


def test_only_the_kernel_imports_opencascade():
    """OCP stays behind ``brepmatch.kernel``: the rest deals in numpy arrays and plain data."""
    found = []
    for path in SRC.rglob("*.py"):
        if _module(path).startswith("brepmatch.kernel"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            names += [a.name for a in node.names] if isinstance(node, ast.Import) else []
            found += [f"{_module(path)} imports {n}" for n in names if n == "OCP" or n.startswith("OCP.")]
    assert found == []


#: kernel modules with no OpenCASCADE in them (plain data), which the numpy layers may use
PURE_KERNEL = ("brepmatch.kernel.samples", "brepmatch.kernel.xt_records")


def test_features_are_numpy_alone():
    """The features never ask the kernel (issue 21: one kernel pass, then numpy): they import
    only the kernel's plain-data modules, and those import no OpenCASCADE."""
    found = []
    for path in (SRC / "features").rglob("*.py"):
        found += [
            f"{_module(path)} imports {m}"
            for m in _imports(path)
            if m.startswith("brepmatch.kernel") and m not in PURE_KERNEL
        ]
    for name in PURE_KERNEL:
        path = SRC.parent / (name.replace(".", "/") + ".py")
        found += [
            f"{name} imports {m}" for m in _imports(path) if m.startswith("brepmatch.kernel") and m not in PURE_KERNEL
        ]
        found += [
            f"{name} imports OCP"
            for m in ast.walk(ast.parse(path.read_text()))
            if isinstance(m, (ast.Import, ast.ImportFrom)) and "OCP" in ast.dump(m)
        ]
    assert found == []


def _function_imports(tree: ast.AST) -> list[ast.stmt]:
    out = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out += [s for s in ast.walk(node) if isinstance(s, (ast.Import, ast.ImportFrom))]
    return sorted(set(out), key=lambda s: s.lineno)


def _is_import(lines: list[str], n: int) -> bool:
    return lines[n].lstrip().startswith(("import ", "from "))


def test_every_import_inside_a_function_says_why():
    """An import inside a function (to keep start-up light, or a heavy library to the one call
    that needs it) carries its reason: a comment on its line or above its block of imports."""
    silent = []
    for path in SRC.rglob("*.py"):
        if "integrations/freecad" in path.as_posix():
            continue
        lines = path.read_text().split("\n")
        for s in _function_imports(ast.parse("\n".join(lines))):
            k = s.lineno - 1
            # the first import of its block (isort's blank line between sections inside it)
            while k > 0 and (
                _is_import(lines, k - 1) or (not lines[k - 1].strip() and k > 1 and _is_import(lines, k - 2))
            ):
                k -= 1
            if "#" not in lines[s.lineno - 1] and not lines[k - 1].lstrip().startswith("#"):
                silent.append(f"{_module(path)}:{s.lineno}")
    assert silent == []


def test_no_function_is_longer_than_sixty_lines():
    """Functions short enough to read at a glance (docstring and signature included)."""
    long = []
    for path in SRC.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.end_lineno - node.lineno >= 60:
                long.append(f"{_module(path)}.{node.name}: {node.end_lineno - node.lineno + 1} lines")
    assert long == []


def test_code_cites_no_issue_numbers():
    """Comments and docstrings explain the code, not the history of its issues."""
    import re

    found = [
        f"{_module(p)}:{k + 1}"
        for p in SRC.rglob("*.py")
        for k, line in enumerate(p.read_text().splitlines())
        if re.search(r"\bissue \d+|\bissues? #\d+", line, re.IGNORECASE)
    ]
    assert found == []
