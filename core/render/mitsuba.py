"""Mitsuba 3 set up for the portal-guided integrator: ``opm.register()`` then ``portalpath``::

    from core.render import mitsuba as opm
    mi = opm.register()                              # variant llvm_ad_rgb, LLVM 19 found
    scene = mi.load_dict({..., "integrator": {"type": "portalpath", "portals": DIR}})

Dr.Jit's LLVM back end needs a recent ``libLLVM`` (19: Debian's 14 and 15 abort in its code
generation). :func:`find_libllvm` looks in ``DRJIT_LIBLLVM_PATH`` first, then in the usual
library folders; :func:`register` sets the variable before Dr.Jit is imported.
"""

from __future__ import annotations

import glob
import os

VARIANT = "llvm_ad_rgb"
LIB_DIRS = ("/usr/lib/x86_64-linux-gnu", "/usr/lib/aarch64-linux-gnu", "/usr/lib64", "/usr/lib", "/usr/local/lib",
            "/usr/lib/llvm-19/lib")
LIB_PATTERNS = ("libLLVM.so.19*", "libLLVM-19.so*", "libLLVM.so.2[0-9]*", "libLLVM-2[0-9].so*")


def find_libllvm() -> str | None:
    """Path of an LLVM (19 or newer) shared library Dr.Jit can use, or None."""
    env = os.environ.get("DRJIT_LIBLLVM_PATH")
    if env and os.path.exists(env):
        return env
    for pattern in LIB_PATTERNS:
        for d in LIB_DIRS:
            hits = sorted(glob.glob(os.path.join(d, pattern)))
            if hits:
                return hits[0]
    return None


def available() -> str:
    """"" when Mitsuba can run here, else the reason it cannot (for a test's skip)."""
    import importlib.util
    try:
        spec = importlib.util.find_spec("mitsuba")
    except ValueError:
        spec = None
    if spec is None or spec.origin is None:
        return "mitsuba is not installed (pip install -r requirements-render.txt)"
    if not os.path.exists(os.path.join(os.path.dirname(spec.origin), "config.py")):
        return f"'import mitsuba' finds {spec.origin}, not Mitsuba 3 (a folder named mitsuba shadows it)"
    if find_libllvm() is None:
        return "no LLVM 19 shared library found (apt-get install libllvm19, or set DRJIT_LIBLLVM_PATH)"
    return ""


def load(variant: str = VARIANT, threads: int | None = 2):
    """Import Mitsuba with ``variant`` set (LLVM found first), Dr.Jit on ``threads`` threads;
    returns the ``mitsuba`` module."""
    lib = find_libllvm()
    if lib is not None:
        os.environ.setdefault("DRJIT_LIBLLVM_PATH", lib)
    import drjit as dr
    import mitsuba as mi
    if not hasattr(mi, "set_variant"):
        raise ImportError(f"'import mitsuba' found {mi.__file__}, not Mitsuba 3: a folder named mitsuba on "
                          "sys.path shadows the package")
    if mi.variant() != variant:
        mi.set_variant(variant)
    if threads is not None:
        dr.set_thread_count(int(threads))
    return mi


def register(variant: str = VARIANT, threads: int | None = 2):
    """Register the ``portalpath`` integrator (and set Mitsuba up); returns the ``mitsuba`` module."""
    mi = load(variant, threads)
    from . import portalpath
    mi.register_integrator("portalpath", lambda props: portalpath.PortalPathIntegrator(props))
    return mi


def integrator(data, alpha: float = 0.3, max_depth: int = 8, rr_depth: int = 5, route: bool = True,
               target: str = "passage", margin: float = 4.0):
    """A ``portalpath`` integrator on an in-memory :class:`core.render.portals.PortalData` (or a
    :class:`core.Extraction`), the same as ``{"type": "portalpath", "portals": DIR}`` on its export."""
    mi = load()
    from . import portalpath
    from .portals import PortalData
    if not isinstance(data, PortalData):
        data = PortalData.from_extraction(data)
    props = mi.Properties("portalpath")
    props["alpha"] = float(alpha)
    props["max_depth"] = int(max_depth)
    props["rr_depth"] = int(rr_depth)
    props["route"] = bool(route)
    props["target"] = str(target)
    props["margin"] = float(margin)
    return portalpath.PortalPathIntegrator(props, data)
