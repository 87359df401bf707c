"""Exit codes of ``blender -b FILE.blend -c openportals extract ...`` in the real Blender 4.3:
the command line must tell the truth.

- Blender could not open the requested .blend (missing or corrupt): exit 1, a message on
  stderr naming the file, nothing written (Blender itself falls back to its default cube and
  goes on, so the command must check what was opened).
- A numeric argument out of range: exit 2, the message names the valid range (resolution
  1..32767, what the analysis can index; voxel size > 0; budget > 0); no silent clamp. A
  resolution in range whose grid does not fit the memory budget: exit 1, before any analysis,
  naming the resolution that fits.
- An ``--out`` that cannot be written (under a regular file; in /proc, which not even root
  can write): exit 2 before any analysis (no "OpenPortals:  30% analyze" progress line).
"""
from __future__ import annotations

import re

import pytest

from .conftest import EXTENSION_ID

ANALYSIS_STARTED = "OpenPortals:  30% analyze"


def _extract(blender_root, installed_user, blend, out, *args, timeout=240):
    return blender_root.blender("-b", blend, "-c", EXTENSION_ID, "extract", "--out", out, *args,
                                user_resources=installed_user, timeout=timeout, check=False)


def _nothing_written(out):
    return not out.exists() or not any(out.rglob("*"))


def _explain(proc):
    return f"exit {proc.returncode}\n--- stdout\n{proc.stdout[-3000:]}\n--- stderr\n{proc.stderr[-3000:]}"


@pytest.mark.parametrize("what", ["missing", "corrupt"])
def test_unreadable_blend_exits_1_naming_the_file(blender_root, installed_user, tmp_path, what):
    blend = tmp_path / f"{what}_scene.blend"
    if what == "corrupt":
        blend.write_bytes(b"BLENDER-v403" + bytes(range(256)) * 8)  # a header, then garbage
    out = tmp_path / "out"
    proc = _extract(blender_root, installed_user, blend, out, "--resolution", "16")
    assert proc.returncode == 1, _explain(proc)
    assert blend.name in proc.stderr, f"stderr does not name {blend.name}\n" + _explain(proc)
    assert _nothing_written(out), f"files written to {out}: {list(out.rglob('*'))}"


RANGES = {  # argument, value: words that must appear in the message (the valid range)
    ("--resolution", "0"): ("1", "32767"),
    ("--resolution", "-5"): ("1", "32767"),
    ("--resolution", "40000"): ("1", "32767"),
    ("--voxel-size", "0"): (r"(> ?0|greater than 0|positive)",),
    ("--budget-mb", "0"): (r"(> ?0|greater than 0|positive)",),
}


@pytest.mark.parametrize("arg,value", list(RANGES), ids=[f"{a}={v}" for a, v in RANGES])
def test_out_of_range_number_exits_2_naming_the_range(blender_root, installed_user, two_rooms_blend, tmp_path,
                                                       arg, value):
    out = tmp_path / "out"
    proc = _extract(blender_root, installed_user, two_rooms_blend, out, arg, value)
    assert proc.returncode == 2, _explain(proc)
    word = arg.lstrip("-").split("-")[0]  # resolution, voxel, budget
    lines = [l for l in proc.stderr.splitlines() if word in l.lower()]
    assert lines, f"no message about {arg} on stderr\n" + _explain(proc)
    for want in RANGES[(arg, value)]:
        assert any(re.search(rf"(?<![\d.]){want}(?![\d.])" if want.isdigit() else want, l) for l in lines), \
            f"the message about {arg} does not give the valid range ({want})\n" + _explain(proc)
    assert ANALYSIS_STARTED not in proc.stdout, "the analysis ran"
    assert _nothing_written(out)


@pytest.mark.parametrize("where", ["under_a_file", "read_only"])
def test_unwritable_out_exits_2_before_any_analysis(blender_root, installed_user, two_rooms_blend, tmp_path, where):
    if where == "under_a_file":
        (tmp_path / "a_file.txt").write_text("not a directory")
        out = tmp_path / "a_file.txt" / "out"
    else:
        out = "/proc/openportals-out"  # /proc is mounted inside the root; nobody can make a directory in it
    proc = _extract(blender_root, installed_user, two_rooms_blend, out, "--resolution", "32")
    assert proc.returncode == 2, _explain(proc)
    assert ANALYSIS_STARTED not in proc.stdout, "the analysis ran before --out was checked\n" + _explain(proc)
    assert "out" in proc.stderr.lower() and str(out).split("/")[-2] in proc.stderr, \
        "stderr does not name the --out path\n" + _explain(proc)


def test_a_resolution_over_the_budget_exits_1_before_any_analysis(blender_root, installed_user, two_rooms_blend,
                                                                  tmp_path):
    out = tmp_path / "out"
    proc = _extract(blender_root, installed_user, two_rooms_blend, out, "--resolution", "5000")
    assert proc.returncode == 1, _explain(proc)
    assert "memory budget" in proc.stderr and re.search(r"resolution=\d+ .*fits", proc.stderr), _explain(proc)
    assert ANALYSIS_STARTED not in proc.stdout and _nothing_written(out)
