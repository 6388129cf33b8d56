"""Kinematics, dynamics and simulation of the PhantomX AX-12 hexapod (Rust: hexapod-kin,
hexapod-dyn and hexapod-sim), with numpy arrays.

Everything but the Python submodules comes from the Rust extension ``hexapod._hexapod``;
``hexapod.gym`` holds the Gymnasium environments (``gymnasium`` needed) and ``hexapod.ray``
the helpers for Ray (``pip install "hexapod[ray]"``).

``SIMD_LEVEL`` says which build of the extension was loaded. A portable wheel
(``scripts/build_wheel.sh``) ships two: ``hexapod/_hexapod.*.so`` built for any x86-64
processor (``"x86-64"``) and ``hexapod/_v3/_hexapod.*.so`` built for x86-64-v3 (AVX2, FMA,
BMI2...; ``"x86-64-v3"``), the latter loaded when the processor has those instructions (on
Linux, read from ``/proc/cpuinfo``; anywhere else, or on any doubt, the portable one). The
environment variable ``HEXAPOD_SIMD=baseline`` or ``HEXAPOD_SIMD=v3`` forces one (the v3 build
dies of an illegal instruction on a processor without AVX2). Built from source (``pip install
./crates/hexapod-py``) there is one extension, for the processor of the machine that built it
(``target-cpu=native``), and ``SIMD_LEVEL`` is ``"native"``.
"""

import os as _os
import sys as _sys


def _load_extension():
    """Puts the v3 build of the extension in ``sys.modules`` as ``hexapod._hexapod`` when it
    is the one to run, so that the imports below take it; returns the SIMD level."""
    here = _os.path.dirname(_os.path.abspath(__file__))
    v3_dir = _os.path.join(here, "_v3")
    forced = _os.environ.get("HEXAPOD_SIMD", "").strip().lower()
    if forced not in ("", "baseline", "v3"):
        raise ImportError(f"HEXAPOD_SIMD is {forced!r}: it must be 'baseline' or 'v3' (or unset)")
    if not _os.path.isdir(v3_dir):
        # Built from source: the one extension, for the building machine's processor.
        if forced:
            raise ImportError(
                f"HEXAPOD_SIMD={forced}: this hexapod was built from source for its machine's "
                "processor and has no other build; unset HEXAPOD_SIMD"
            )
        return "native"
    if forced == "baseline" or (not forced and not _has_x86_64_v3()):
        return "x86-64"
    import importlib.machinery
    import importlib.util

    name = __name__ + "._hexapod"
    paths = [
        _os.path.join(v3_dir, "_hexapod" + suffix)
        for suffix in importlib.machinery.EXTENSION_SUFFIXES
    ]
    path = next((p for p in paths if _os.path.isfile(p)), None)
    if path is None:
        if forced:
            raise ImportError(f"HEXAPOD_SIMD=v3: no v3 build of the extension in {v3_dir}")
        return "x86-64"
    loader = importlib.machinery.ExtensionFileLoader(name, path)
    # A spec with a location, so that the module's __file__ is the v3 file.
    spec = importlib.util.spec_from_file_location(name, path, loader=loader)
    module = importlib.util.module_from_spec(spec)
    _sys.modules[name] = module
    try:
        loader.exec_module(module)
    except BaseException:
        del _sys.modules[name]
        raise
    return "x86-64-v3"


# The instructions x86-64-v3 adds to x86-64-v2, by their names in /proc/cpuinfo (LZCNT is
# "abm"); x86-64-v2's own (SSE3, SSSE3, SSE4.1, SSE4.2, POPCNT, CMPXCHG16B, LAHF) with them.
_V3_FLAGS = frozenset(
    "avx avx2 bmi1 bmi2 f16c fma abm movbe xsave "
    "pni ssse3 sse4_1 sse4_2 popcnt cx16 lahf_lm".split()
)


def _has_x86_64_v3():
    """Whether every processor of this Linux machine lists the x86-64-v3 instructions (the
    kernel lists AVX only if it saves the AVX registers); false anywhere else and on errors."""
    if not _sys.platform.startswith("linux"):
        return False
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as cpuinfo:
            flag_lines = [line for line in cpuinfo if line.startswith("flags")]
    except OSError:
        return False
    return bool(flag_lines) and all(
        _V3_FLAGS <= set(line.partition(":")[2].split()) for line in flag_lines
    )


SIMD_LEVEL = _load_extension()
"""The build of the extension loaded: ``"x86-64-v3"`` or ``"x86-64"`` (the portable wheel's
two) or ``"native"`` (built from source for the building machine's processor)."""

from . import _hexapod  # noqa: E402 (after the choice of the build)
from ._hexapod import *  # noqa: E402, F403 (the extension's names are the package's)
from ._hexapod import __version__  # noqa: E402

__all__ = [*_hexapod.__all__, "SIMD_LEVEL"]
