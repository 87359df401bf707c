"""The house rules of the code base, checked on the tree itself (no Blender needed).

- the core never imports Blender; every module of the add-on does (whatever could run
  without Blender belongs in the core);
- no file over 400 lines, no function over 80 lines, in the core and the add-on;
- a private name (a leading underscore) is used only in its own module: no module imports
  another's, and no public function takes more than 8 parameters;
- the README's library example runs as written.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CORE = sorted((ROOT / "core").rglob("*.py"))
ADDON = sorted((ROOT / "openportals_addon").glob("*.py"))
BLENDER = {"bpy", "mathutils", "bmesh", "gpu", "blf", "addon_utils"}


def _imports(path: Path) -> set[str]:
    """Top-level names of every module ``path`` imports, anywhere in the file."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split(".")[0])
    return out


def _module_level_imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {a.name.split(".")[0] for node in tree.body if isinstance(node, ast.Import) for a in node.names}


@pytest.mark.parametrize("path", CORE, ids=lambda p: str(p.relative_to(ROOT)))
def test_the_core_never_imports_blender(path):
    assert not _imports(path) & BLENDER


@pytest.mark.parametrize("path", ADDON, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_addon_module_is_blender_glue(path):
    assert "bpy" in _module_level_imports(path), f"{path.name} does not import bpy: it belongs in the core"


def test_the_addon_imports_the_core_one_way():
    """Relatively, as the sibling of the extension package; no try/except, no top-level ``core``."""
    for path in ADDON:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.level == 0:
                assert node.module.split(".")[0] != "core", f"{path.name}: absolute import of core"
            if isinstance(node, ast.Import):
                assert all(a.name.split(".")[0] != "core" for a in node.names), path.name
            if isinstance(node, ast.Try):
                for h in node.handlers:
                    assert not (isinstance(h.type, ast.Name) and h.type.id == "ImportError"), path.name


@pytest.mark.parametrize("path", CORE + ADDON, ids=lambda p: str(p.relative_to(ROOT)))
def test_files_and_functions_stay_small(path):
    text = path.read_text(encoding="utf-8")
    assert text.count("\n") <= 400, f"{path.name}: {text.count(chr(10))} lines"
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            length = node.end_lineno - node.lineno + 1
            assert length <= 80, f"{path.name}: {node.name} is {length} lines"


def _private_imports(path: Path) -> list[str]:
    """``module.name`` of every private name ``path`` imports from another module."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module != "__future__":
            out += [f"{node.module}.{a.name}" for a in node.names if a.name.startswith("_")]
    return out


@pytest.mark.parametrize("path", CORE + ADDON, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_module_imports_another_modules_private_name(path):
    assert not _private_imports(path), f"{path.name} imports private names: make them public in a third module"


def test_the_private_import_check_sees_one(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("from .polygons import _uv, merge\nfrom __future__ import annotations\n")
    assert _private_imports(bad) == ["polygons._uv"]


MAX_PARAMETERS = 8


def _parameter_count(fn: ast.FunctionDef | ast.AsyncFunctionDef, method: bool) -> int:
    """Every parameter, keyword-only ones included; ``*args`` and ``**kwargs`` one each; not a
    method's ``self`` or ``cls``."""
    a = fn.args
    n = len(a.posonlyargs) + len(a.args) + len(a.kwonlyargs) + (a.vararg is not None) + (a.kwarg is not None)
    static = any(isinstance(d, ast.Name) and d.id == "staticmethod" for d in fn.decorator_list)
    return n - (method and not static and bool(a.posonlyargs or a.args))


def _public_functions(tree: ast.Module):
    """(qualified name, parameter count) of the module's public functions and public methods."""
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and not node.name.startswith("_"):
            yield node.name, _parameter_count(node, method=False)
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)) and not item.name.startswith("_"):
                    yield f"{node.name}.{item.name}", _parameter_count(item, method=True)


@pytest.mark.parametrize("path", CORE + ADDON, ids=lambda p: str(p.relative_to(ROOT)))
def test_public_functions_take_at_most_eight_parameters(path):
    """Eight parameters is a lot: more is two functions, or options grouped in a small frozen dataclass."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    over = [f"{name} ({n})" for name, n in _public_functions(tree) if n > MAX_PARAMETERS]
    assert not over, f"{path.relative_to(ROOT)}: more than {MAX_PARAMETERS} parameters: {', '.join(over)}"


def test_the_parameter_count_counts_every_kind():
    tree = ast.parse("def f(a, /, b, *args, c, d=1, **kw): pass\n"
                     "class K:\n    def m(self, a, *, b): pass\n    @staticmethod\n    def s(a, b): pass\n"
                     "    def _hidden(self, a, b, c, d, e, f, g, h, i): pass\n"
                     "def _private(a, b, c, d, e, f, g, h, i): pass\n")
    assert dict(_public_functions(tree)) == {"f": 6, "K.m": 2, "K.s": 2}


def test_readme_library_example_runs():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## The core as a library", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - the README's own example
    assert namespace["res"].regions and namespace["out"].exit_rate > 0
