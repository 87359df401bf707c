"""The house rules of the code base, checked on the tree itself (no Blender needed).

- the core never imports Blender; every module of the add-on does (whatever could run
  without Blender belongs in the core);
- no file over 400 lines, no function over 80 lines, in the core and the add-on;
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


def test_readme_library_example_runs():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## The core as a library", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - the README's own example
    assert namespace["res"].regions and namespace["out"].exit_rate > 0
