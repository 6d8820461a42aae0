"""The numba cache stays valid across an edit: a kernel is recompiled when a function it inlines
from another module changes, with nothing deleted by hand (rotor_twin/numba_cache.py)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from rotor_twin import numba_cache

EQUATIONS = '''
from numba import njit


@njit(inline="always")
def f(x):
    return {factor} * x
'''

KERNEL = '''
from numba import njit

from pkg.equations import f


@njit(cache=True)
def kernel(y, n):
    s = 0.0
    for i in range(n):
        s += f(y + i)
    return s
'''

RUNNER = '''
import json, os, sys
from pathlib import Path
sys.path.insert(0, sys.argv[1])
from rotor_twin import numba_cache   # the package's own configure() ran on import
os.environ.pop("NUMBA_CACHE_DIR", None)
if sys.argv[3] == "keyed":
    numba_cache.configure(package=Path(sys.argv[1]) / "pkg", root=Path(sys.argv[2]))
else:  # numba's own keying: one fixed directory
    os.environ["NUMBA_CACHE_DIR"] = sys.argv[2] + "/fixed"
import pkg.kernel as k
value = k.kernel(1.0, 3)
print(json.dumps({"value": value, "hits": sum(k.kernel.stats.cache_hits.values()),
                  "dir": os.environ["NUMBA_CACHE_DIR"]}))
'''


def _write_pkg(root: Path, factor: float) -> None:
    pkg = root / "pkg"
    pkg.mkdir(exist_ok=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "equations.py").write_text(EQUATIONS.format(factor=factor))
    (pkg / "kernel.py").write_text(KERNEL)


def _run(root: Path, cache: Path, mode: str) -> dict:
    env = dict(os.environ)
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", RUNNER, str(root), str(cache), mode], env=env,
                         capture_output=True, text=True, timeout=300, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_an_edit_of_an_inlined_function_recompiles_the_kernel(tmp_path):
    src, cache = tmp_path / "src", tmp_path / "cache"
    src.mkdir()
    _write_pkg(src, 2.0)
    first = _run(src, cache, "keyed")
    again = _run(src, cache, "keyed")
    assert first["value"] == again["value"] == 2.0 * (1 + 2 + 3)
    assert first["hits"] == 0 and again["hits"] == 1  # the cache is used while nothing changed
    _write_pkg(src, 3.0)  # kernel.py untouched: only the function it inlines changes
    edited = _run(src, cache, "keyed")
    assert edited["value"] == 3.0 * (1 + 2 + 3)
    assert edited["dir"] != first["dir"]


def test_numba_alone_keeps_the_stale_kernel(tmp_path):
    """Why the keyed directory exists: numba keys a kernel by its own file only."""
    src, cache = tmp_path / "src", tmp_path / "cache"
    src.mkdir()
    _write_pkg(src, 2.0)
    assert _run(src, cache, "numba")["value"] == 12.0
    _write_pkg(src, 3.0)
    assert _run(src, cache, "numba")["value"] == 12.0  # stale: 18 is the right answer


def test_a_user_setting_is_kept_and_old_directories_are_pruned(tmp_path):
    env = {"NUMBA_CACHE_DIR": "/somewhere/else"}
    assert numba_cache.configure(env=env, root=tmp_path) is None
    assert env["NUMBA_CACHE_DIR"] == "/somewhere/else"
    parent = tmp_path / "numba"
    for i in range(numba_cache.KEEP + 3):
        d = parent / f"old{i}"
        d.mkdir(parents=True)
        os.utime(d, (1_000_000 + i, 1_000_000 + i))
    env = {}
    chosen = numba_cache.configure(env=env, root=tmp_path)
    assert chosen is not None and env["NUMBA_CACHE_DIR"] == str(chosen)
    left = sorted(d.name for d in parent.iterdir())
    assert chosen.name in left and len(left) == numba_cache.KEEP
    # the newest old directories are the ones kept
    newest = range(numba_cache.KEEP + 3)[-(numba_cache.KEEP - 1):]
    assert set(left) - {chosen.name} == {f"old{i}" for i in newest}


def test_the_hash_follows_numba_sources_only(tmp_path):
    pkg = tmp_path / "p"
    pkg.mkdir()
    (pkg / "a.py").write_text("from numba import njit\n")
    (pkg / "cli.py").write_text("print('hello')\n")
    h0 = numba_cache.source_hash(pkg)
    (pkg / "cli.py").write_text("print('changed')\n")
    assert numba_cache.source_hash(pkg) == h0
    (pkg / "a.py").write_text("from numba import njit  # edited\n")
    assert numba_cache.source_hash(pkg) != h0
