"""Every output is written under a temporary name in its own folder and renamed into place when
it is complete, so that a crash never leaves a half file under the real name (a rename within
one folder is atomic on POSIX)."""
from __future__ import annotations

import os

__all__ = ["partial_path", "finish_partial"]


def partial_path(path: str | os.PathLike) -> str:
    """`DIR/.NAME.partial`: where NAME is written until it is complete."""
    head, tail = os.path.split(os.fspath(path))
    return os.path.join(head, f".{tail}.partial")


def finish_partial(path: str | os.PathLike) -> str:
    """Rename the complete `partial_path(path)` to `path`; returns `path`."""
    os.replace(partial_path(path), path)
    return os.fspath(path)
