"""Where numba keeps the compiled kernels: a cache directory keyed by the source it was built from.

numba's own cache is keyed by the file that defines a compiled function (its modification time
and size). A kernel in ``kernel.py`` that inlines the right-hand side of ``equations.py`` or a
step of ``integrate/`` is therefore *not* recompiled when only those files change: the cache
would hand back machine code built from the old equations. This module sets
``NUMBA_CACHE_DIR`` to a directory named after a hash of every Python source file of the
package (and of the numba version), so that any edit of the package selects a fresh directory
and every kernel is compiled again from the current source, with nothing to delete by hand.

A ``NUMBA_CACHE_DIR`` that the user has set is left alone. The root is
``$ROTOR_TWIN_CACHE`` or ``$XDG_CACHE_HOME/rotor-twin`` (``~/.cache/rotor-twin``); the oldest
directories beyond :data:`KEEP` are removed.
"""
from __future__ import annotations

import hashlib
import os
import shutil
from collections.abc import MutableMapping
from importlib import metadata
from pathlib import Path

__all__ = ["KEEP", "cache_dir", "configure", "source_hash"]

KEEP = 4
"""How many cache directories (source versions) are kept under the root."""

_PACKAGE = Path(__file__).resolve().parent


def source_hash(package: Path, salt: str = "") -> str:
    """Hex digest of ``salt`` and the names and contents of the package's files that use numba.

    A file that does not mention numba cannot contribute compiled code, so editing it (the
    CLI, a node, a report) keeps the cache.
    """
    h = hashlib.sha256(salt.encode())
    for p in sorted(package.rglob("*.py")):
        data = p.read_bytes()
        if b"numba" in data:
            h.update(p.relative_to(package).as_posix().encode())
            h.update(b"\0")
            h.update(data)
    return h.hexdigest()[:16]


def _default_root(env: MutableMapping[str, str]) -> Path:
    if env.get("ROTOR_TWIN_CACHE"):
        return Path(env["ROTOR_TWIN_CACHE"])
    base = env.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "rotor-twin"


def cache_dir(package: Path = _PACKAGE, root: Path | None = None, salt: str = "",
              env: MutableMapping[str, str] | None = None) -> Path:
    """The numba cache directory for the current source of ``package``."""
    e = os.environ if env is None else env
    r = _default_root(e) if root is None else root
    return r / "numba" / source_hash(package, salt)


def _prune(parent: Path, keep: Path) -> None:
    try:
        dirs = sorted((d for d in parent.iterdir() if d.is_dir() and d != keep),
                      key=lambda d: d.stat().st_mtime, reverse=True)
    except OSError:
        return
    for d in dirs[KEEP - 1:]:
        shutil.rmtree(d, ignore_errors=True)


def configure(env: MutableMapping[str, str] | None = None, package: Path = _PACKAGE,
              root: Path | None = None) -> Path | None:
    """Set ``NUMBA_CACHE_DIR`` in ``env`` (default ``os.environ``) unless the user set it.

    Must run before numba is imported (``rotor_twin/__init__.py`` calls it). Returns the
    directory chosen, or None when the user's setting is kept or no cache directory can be made
    (numba then falls back to its own ``__pycache__`` placement).
    """
    e = os.environ if env is None else env
    if e.get("NUMBA_CACHE_DIR"):
        return None
    try:  # the version without importing numba, which reads NUMBA_CACHE_DIR at import
        salt = metadata.version("numba")
    except metadata.PackageNotFoundError:  # pragma: no cover - numba is a dependency
        salt = ""
    d = cache_dir(package, root, salt, e)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    os.utime(d)
    _prune(d.parent, d)
    e["NUMBA_CACHE_DIR"] = str(d)
    return d
