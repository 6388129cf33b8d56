"""Kinematics, dynamics and simulation of the PhantomX AX-12 hexapod (Rust: hexapod-kin,
hexapod-dyn and hexapod-sim), with numpy arrays.

Everything but the Python submodules comes from the Rust extension ``hexapod._hexapod``;
``hexapod.gym`` holds the Gymnasium environments (``gymnasium`` needed) and ``hexapod.ray``
the helpers for Ray (``pip install "hexapod[ray]"``).
"""

from . import _hexapod
from ._hexapod import *  # noqa: F403 (the extension's names are the package's)
from ._hexapod import __version__

__all__ = list(_hexapod.__all__)
