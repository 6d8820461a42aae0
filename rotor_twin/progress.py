"""A progress bar that shows only on a terminal (tqdm), silent in CI and pipes."""
from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any


@contextmanager
def bar(total: float, unit: str = "", enabled: bool = True, desc: str = "") -> Iterator[Any]:
    """A tqdm bar if enabled and stderr is a TTY, else a no-op object with ``update``."""
    if enabled and sys.stderr.isatty():
        from tqdm import tqdm

        with tqdm(total=total, unit=unit, desc=desc, leave=False) as b:
            yield b
    else:
        class _Null:
            def update(self, n: float = 1) -> None:
                pass

        yield _Null()
