"""Build the OpenPortals extension: one zip per platform, with that platform's wheels.

    python tools/build_extension.py [--out dist] [--platforms linux-x64,...] [--wheels DIR] [--offline]

The repository root is the extension package (blender_manifest.toml, __init__.py). For each
platform the wheels of embreex and connected-components-3d for CPython 3.11 (Blender 4.2-4.4)
and 3.13 (Blender 4.5+/5.x) are fetched with ``pip download --only-binary=:all:`` into a cache,
the manifest is rewritten with ``platforms = [<one>]`` and ``wheels = [...]``, and the files not
excluded by ``[build] paths_exclude_pattern`` are zipped as Blender's ``extension build
--split-platforms`` would. numpy is never bundled: Blender ships it. :func:`validate` checks a
zip the way Blender's validator does (the real ``blender --command extension validate`` is run
by the binary test tier).
"""

from __future__ import annotations

import argparse
import fnmatch
import os
import re
import subprocess
import sys
import tomllib
import zipfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

PYTHONS = ("3.11", "3.13")
PACKAGES = ("embreex==4.4.0.post1", "connected-components-3d==4.1.1")
#: pip platform tags per Blender platform. Linux wheels of both packages are manylinux_2_28
#: (glibc 2.28, what Blender 4.2+ needs anyway); macOS wheels of embreex need macOS 13.
PLATFORM_TAGS = {
    "linux-x64": ["manylinux_2_28_x86_64", "manylinux_2_27_x86_64", "manylinux_2_24_x86_64",
                  "manylinux_2_17_x86_64", "manylinux2014_x86_64"],
    "windows-x64": ["win_amd64"],
    "macos-arm64": ["macosx_13_0_arm64", "macosx_12_0_arm64", "macosx_11_0_arm64"],
    "macos-x64": ["macosx_13_0_x86_64", "macosx_10_13_x86_64", "macosx_10_9_x86_64"],
    "linux-arm64": ["manylinux_2_28_aarch64", "manylinux_2_24_aarch64", "manylinux_2_17_aarch64",
                    "manylinux2014_aarch64"],
}
DEFAULT_PLATFORMS = ("linux-x64", "windows-x64", "macos-arm64", "macos-x64", "linux-arm64")
#: Packages the add-on can do without (it then falls back, and says so in the panel).
OPTIONAL = {"embreex"}


def _dist_name(pkg):
    return re.split(r"[=<>!]", pkg)[0].replace("-", "_").lower()


def fetch_wheels(platform, cache, offline=False):
    """Wheels for ``platform`` in ``cache`` (downloaded if missing); returns (paths, missing)."""
    os.makedirs(cache, exist_ok=True)
    paths, missing = [], []
    for py in PYTHONS:
        tag = "cp" + py.replace(".", "")
        for pkg in PACKAGES:
            name, version = _dist_name(pkg), pkg.split("==")[1]
            have = _find(cache, name, version, tag, platform)
            if have is None and not offline:
                cmd = [sys.executable, "-m", "pip", "download", "--quiet", "--no-deps", "--only-binary=:all:",
                       "--python-version", py, "--implementation", "cp", "--dest", cache, pkg]
                for t in PLATFORM_TAGS[platform]:
                    cmd += ["--platform", t]
                subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                have = _find(cache, name, version, tag, platform)
            if have is None:
                missing.append(f"{name} {version} for Python {py} on {platform}")
            else:
                paths.append(have)
    return paths, missing


def _find(cache, name, version, tag, platform):
    tags = PLATFORM_TAGS[platform]
    for f in sorted(os.listdir(cache)):
        if not f.endswith(".whl"):
            continue
        parts = f[:-4].split("-")
        if parts[0].lower() != name or parts[1] != version or parts[2] != tag:
            continue
        if any(t in parts[-1].split(".") for t in tags):
            return os.path.join(cache, f)
    return None


def _excluded(rel, patterns):
    """Blender's paths_exclude_pattern semantics (gitignore-like): '/x' anchors at the root,
    a trailing '/' matches directories, otherwise the pattern matches any path component."""
    parts = rel.split("/")
    for pat in patterns:
        anchored = pat.startswith("/")
        p = pat.strip("/")
        is_dir = pat.endswith("/")
        if anchored:
            if fnmatch.fnmatch(parts[0], p) and (not is_dir or len(parts) > 1):
                return True
            if "/" in p and fnmatch.fnmatch(rel, p + ("/*" if is_dir else "")):
                return True
        else:
            comps = parts[:-1] if is_dir else parts
            if any(fnmatch.fnmatch(c, p) for c in comps):
                return True
    return False


def package_files(root=ROOT, manifest=None):
    """Relative paths of the files that go into the zip (manifest excluded)."""
    if manifest is None:
        with open(os.path.join(root, "blender_manifest.toml"), "rb") as fh:
            manifest = tomllib.load(fh)
    pats = manifest.get("build", {}).get("paths_exclude_pattern", [])
    out = []
    for d, dirs, files in os.walk(root):
        rd = os.path.relpath(d, root).replace(os.sep, "/")
        rd = "" if rd == "." else rd + "/"
        dirs[:] = sorted(x for x in dirs if not _excluded(rd + x + "/", pats))
        for f in sorted(files):
            rel = rd + f
            if rel != "blender_manifest.toml" and not _excluded(rel, pats):
                out.append(rel)
    return out


def _toml_value(v):
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(v)


def platform_manifest(text, platform, wheels):
    """The manifest text with ``platforms`` and ``wheels`` set for one platform."""
    text = re.sub(r"(?m)^platforms\s*=.*$", "platforms = " + _toml_value([platform]), text)
    text = re.sub(r"(?m)^wheels\s*=.*$", "wheels = " + _toml_value([f"./wheels/{os.path.basename(w)}" for w in wheels]),
                  text)
    return text


def build(out="dist", platforms=DEFAULT_PLATFORMS, cache=None, offline=False, root=ROOT, log=print):
    """Build one zip per platform into ``out``; returns {platform: zip path}."""
    cache = cache or os.path.join(root, ".cache", "wheels")
    with open(os.path.join(root, "blender_manifest.toml"), encoding="utf-8") as fh:
        text = fh.read()
    man = tomllib.loads(text)
    files = package_files(root, man)
    os.makedirs(out, exist_ok=True)
    built = {}
    for plat in platforms:
        wheels, missing = fetch_wheels(plat, cache, offline)
        hard = [m for m in missing if m.split()[0] not in OPTIONAL]
        if hard:
            log(f"skip {plat}: no wheel for " + "; ".join(hard))
            continue
        for m in missing:
            log(f"{plat}: no wheel for {m}: the add-on falls back (Blender's BVHTree / NumPy)")
        path = os.path.join(out, f"{man['id']}-{man['version']}-{plat.replace('-', '_')}.zip")
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("blender_manifest.toml", platform_manifest(text, plat, wheels))
            for rel in files:
                z.write(os.path.join(root, rel), rel)
            for w in wheels:
                z.write(w, "wheels/" + os.path.basename(w), compress_type=zipfile.ZIP_STORED)
        problems = validate(path)
        if problems:
            raise SystemExit(f"{path} is not valid:\n  " + "\n  ".join(problems))
        built[plat] = path
        log(f"built {path} ({len(wheels)} wheels, {os.path.getsize(path) // 1024} KiB)")
    return built


_ID = re.compile(r"^[a-z][a-z0-9_]*$")
_VERSION = re.compile(r"^\d+\.\d+\.\d+$")
KNOWN_PLATFORMS = {"windows-x64", "windows-arm64", "macos-x64", "macos-arm64", "linux-x64", "linux-arm64"}
KNOWN_PERMISSIONS = {"files", "network", "clipboard", "camera", "microphone"}
ADDON_TAGS = {"3D View", "Add Curve", "Add Mesh", "Animation", "Bake", "Camera", "Compositing", "Development",
              "Game Engine", "Geometry Nodes", "Grease Pencil", "Import-Export", "Lighting", "Material",
              "Modeling", "Mesh", "Node", "Object", "Paint", "Physics", "Pipeline", "Render", "Rigging", "Scene",
              "Sculpt", "Sequencer", "System", "Text Editor", "Tracking", "User Interface", "UV"}


def validate(path):
    """Problems with an extension zip, in the spirit of ``blender --command extension validate``
    (manifest fields and their limits, wheels present, package importable at the root)."""
    problems = []
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        if "blender_manifest.toml" not in names:
            return ["no blender_manifest.toml at the root of the zip"]
        try:
            m = tomllib.loads(z.read("blender_manifest.toml").decode("utf-8"))
        except tomllib.TOMLDecodeError as e:
            return [f"manifest is not valid TOML: {e}"]
    for key in ("schema_version", "id", "version", "name", "tagline", "maintainer", "type",
                "blender_version_min", "license"):
        if key not in m:
            problems.append(f"manifest lacks '{key}'")
    if not _ID.match(str(m.get("id", ""))):
        problems.append("id must be a lower-case identifier")
    tag = str(m.get("tagline", ""))
    if len(tag) > 64:
        problems.append(f"tagline is {len(tag)} characters (at most 64)")
    if tag[-1:] in ".!?,;:":
        problems.append("tagline must not end in punctuation")
    for key in ("version", "blender_version_min"):
        if key in m and not _VERSION.match(str(m[key])):
            problems.append(f"{key} must be X.Y.Z")
    if m.get("type") not in ("add-on", "theme"):
        problems.append("type must be 'add-on' or 'theme'")
    lic = m.get("license", [])
    if not lic or not all(str(x).startswith("SPDX:") for x in lic):
        problems.append("license must be a list of SPDX: identifiers")
    bad_tags = [t for t in m.get("tags", []) if t not in ADDON_TAGS]
    if bad_tags:
        problems.append(f"unknown tags {bad_tags}")
    plats = m.get("platforms", [])
    if any(p not in KNOWN_PLATFORMS for p in plats):
        problems.append(f"unknown platform in {plats}")
    for w in m.get("wheels", []):
        if w.removeprefix("./") not in names:
            problems.append(f"wheel {w} listed but not in the zip")
        if os.path.basename(w).startswith("numpy-"):
            problems.append("numpy must not be bundled (Blender ships it)")
    for k, v in m.get("permissions", {}).items():
        if k not in KNOWN_PERMISSIONS:
            problems.append(f"unknown permission '{k}'")
        if not isinstance(v, str) or not v or len(v) > 64 or v[-1:] in ".!?":
            problems.append(f"permission '{k}' needs a reason of 1-64 characters without final punctuation")
    if "__init__.py" not in names:
        problems.append("no __init__.py at the root: the zip is not a package")
    for bad in ("tests/", "bench/", ".", "sample_blends/", "dist/", "tools/"):
        if any(n.startswith(bad) for n in names):
            problems.append(f"{bad} should be excluded by paths_exclude_pattern")
    return problems


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "dist"))
    ap.add_argument("--platforms", default=",".join(DEFAULT_PLATFORMS))
    ap.add_argument("--wheels", help="wheel cache directory (default .cache/wheels)")
    ap.add_argument("--offline", action="store_true", help="only use wheels already in the cache")
    a = ap.parse_args(argv)
    built = build(a.out, [p for p in a.platforms.split(",") if p], a.wheels, a.offline)
    return 0 if built else 1


if __name__ == "__main__":
    sys.exit(main())
