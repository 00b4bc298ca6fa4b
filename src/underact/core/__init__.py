"""Pure NumPy kernels of the Dollar & Howe (2011) grasp model.

Everything here works in the paper's non-dimensional units: lengths in link
lengths ``l``, torques in ``k1`` (so a torque is also a spring deflection in
radians), forces in ``k1/l``, skin stiffness in ``k1/l**2``, angles in radians.
Nothing in this package imports plotting, I/O, CLI or parallel engines.
"""

import hashlib
import os
from pathlib import Path

import numba


def _compiled_cache_dir() -> str | None:
    """A folder for Numba's compiled kernels that changes whenever any core source changes.

    Numba keys a cached kernel on its own file only: a kernel cached before a
    function it calls in another module changed would be loaded stale. So the
    cache lives in a folder named after a digest of every source file here
    (under ``UNDERACT_CACHE_DIR``, ``NUMBA_CACHE_DIR`` or the user's cache
    folder); None (Numba's default) if no such folder can be made.
    """
    here = Path(__file__).parent
    digest = hashlib.sha256()
    for path in sorted(here.rglob("*.py")):
        digest.update(path.relative_to(here).as_posix().encode())
        digest.update(path.read_bytes())
    root = (os.environ.get("UNDERACT_CACHE_DIR") or os.environ.get("NUMBA_CACHE_DIR")
            or os.path.join(os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
                            "underact"))
    folder = os.path.join(root, "numba-" + digest.hexdigest()[:16])
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError:
        return None
    return folder


_folder = _compiled_cache_dir()
if _folder is not None:
    numba.config.CACHE_DIR = _folder  # type: ignore[attr-defined]
