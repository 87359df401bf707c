"""The extension zips: one per platform, valid manifests, the right wheels, no tests inside."""

import os
import tomllib
import zipfile

import pytest

from tools import build_extension as be


def test_one_valid_zip_per_platform(built_zips):
    for plat in ("linux-x64", "windows-x64", "macos-arm64"):
        assert plat in built_zips, f"no zip for {plat}"
    for plat, path in built_zips.items():
        assert be.validate(path) == []
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
            m = tomllib.loads(z.read("blender_manifest.toml").decode())
        assert m["id"] == "openportals" and m["platforms"] == [plat]
        assert len(m["tagline"]) <= 64 and m["blender_version_min"] == "4.2.0"
        assert "files" in m["permissions"]
        wheels = [os.path.basename(w) for w in m["wheels"]]
        assert not any(w.startswith("numpy") for w in wheels)
        for py in ("cp311", "cp313"):
            assert any(w.startswith("connected_components_3d") and f"-{py}-" in w for w in wheels)
            if plat != "linux-arm64":  # embreex has no Linux arm64 wheel: the add-on falls back
                assert any(w.startswith("embreex") and f"-{py}-" in w for w in wheels)
        assert "__init__.py" in names and "core/analysis/pipeline.py" in names
        # what only tests and benchmarks use stays out of the shipped zip
        assert "core/scenes/synthetic.py" not in names and "core/scenes/obj.py" not in names
        assert "openportals_addon/operators.py" in names
        assert not any(n.startswith(("tests/", "tools/", "bench/", ".", "docs/")) for n in names)


def test_validator_catches_bad_manifests(tmp_path):
    bad = tmp_path / "bad.zip"
    with zipfile.ZipFile(bad, "w") as z:
        z.writestr("blender_manifest.toml", 'schema_version = "1.0.0"\nid = "Open-Portals"\n'
                   'tagline = "' + "x" * 70 + '."\nwheels = ["./wheels/numpy-1.whl"]\n')
    problems = "\n".join(be.validate(bad))
    for word in ("lacks 'version'", "identifier", "71 characters", "punctuation", "numpy", "__init__"):
        assert word in problems


@pytest.mark.parametrize("rel,excluded", [("tests/addon/x.py", True), (".git", True), ("core/a.py", False),
                                          ("a/__pycache__/b.pyc", True), ("sample_blends/x.blend", True)])
def test_exclude_patterns(rel, excluded):
    m = tomllib.load(open(os.path.join(be.ROOT, "blender_manifest.toml"), "rb"))
    assert be._excluded(rel, m["build"]["paths_exclude_pattern"]) is excluded
