"""Progress bars (tqdm) for long plans and adaptations, silent when not on a terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager


@contextmanager
def progress_bar(total: int, desc: str, *, enabled: bool = True) -> Iterator[Callable[[int], None]]:
    """Yield ``update(done)``; shows a bar on stderr when enabled and stderr is a terminal."""
    if not enabled or not sys.stderr.isatty():
        yield lambda done: None
        return
    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, leave=False, file=sys.stderr, dynamic_ncols=True)
    last = [0]

    def update(done: int) -> None:
        bar.update(max(0, done - last[0]))
        last[0] = max(last[0], done)

    try:
        yield update
    finally:
        bar.close()
