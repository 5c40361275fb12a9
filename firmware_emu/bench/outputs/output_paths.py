"""Where a run will write (`--out`, `--tap STREAM=FILE`, `--vcd FILE`, `--timeline FILE`),
checked before anything is written or removed, so a run refused for one of them leaves every
file as it was.

    check_output_paths("out", {"radio-down": "down.bin"}, "mcu.vcd", outputs=OUTPUT_FILES,
                       files={"--timeline": "irq.json"})

Each problem is one ScenarioError naming the option: a `--out` that is a file or cannot be made,
a tap, VCD or timeline file that is a directory or whose directory is missing or not writable,
and two options (or a tap and one of the run's own outputs in `--out`) naming the same file,
which would leave neither complete.
"""
from __future__ import annotations

import os

from plant.config import ScenarioError

__all__ = ["check_output_paths", "make_directory", "remove_directories"]


def check_output_paths(out_dir: str | None, taps: dict[str, str] | None = None,
                       vcd: str | None = None, *, outputs: tuple[str, ...] = (),
                       outputs_under: dict[str, tuple[str, ...]] | None = None,
                       files: dict[str, str | None] | None = None) -> None:
    """`outputs`: the names the run writes in `out_dir`; `outputs_under`: a subdirectory of
    `out_dir` -> the endings of the files the run owns there (e.g. {"plots": (".png",)});
    `files`: other single-file options, label -> path or None (e.g. {"--timeline": path})."""
    owner: dict[str, str] = {}
    if out_dir:
        _check_directory("--out", out_dir)
        for name in outputs:
            owner[os.path.realpath(os.path.join(out_dir, name))] = f"the run's {name} in --out"
    paths = [(f"--tap {stream}={path}", path) for stream, path in (taps or {}).items()]
    for label, path in (("--vcd", vcd), *(files or {}).items()):
        if path is not None:
            paths.append((f"{label} {path}", path))
    for label, path in paths:
        _check_file(label, path, out_dir)
        key = os.path.realpath(path)
        if key in owner:
            raise ScenarioError(f"{label}: is also {owner[key]}")
        for sub, endings in (outputs_under or {}).items():
            if (out_dir and os.path.dirname(key) == os.path.realpath(os.path.join(out_dir, sub))
                    and key.endswith(endings)):
                raise ScenarioError(f"{label}: is in --out's {sub}/, whose {'/'.join(endings)} "
                                    "files are the run's")
        owner[key] = label.split("=")[0] + "'s file"


def _check_directory(label: str, path: str) -> None:
    """A directory that is there and writable, or can be made (its nearest existing ancestor is
    a writable directory)."""
    if os.path.exists(path):
        if not os.path.isdir(path):
            raise ScenarioError(f"{label} {path}: not a directory")
        if not os.access(path, os.W_OK | os.X_OK):
            raise ScenarioError(f"{label} {path}: not writable")
        return
    parent = os.path.dirname(os.path.abspath(path))
    while not os.path.exists(parent):
        parent = os.path.dirname(parent)
    if not os.path.isdir(parent):
        raise ScenarioError(f"{label} {path}: cannot be made: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ScenarioError(f"{label} {path}: cannot be made: {parent} is not writable")


def _check_file(label: str, path: str, out_dir: str | None) -> None:
    """A file that can be written (as `.NAME.partial` beside it, then renamed): not a directory,
    in a directory that is there and writable, or in `out_dir` (checked, made if need be)."""
    if os.path.isdir(path):
        raise ScenarioError(f"{label}: is a directory, not a file")
    directory = os.path.dirname(os.path.abspath(path))
    if out_dir and os.path.realpath(directory) == os.path.realpath(out_dir):
        return
    if not os.path.isdir(directory):
        raise ScenarioError(f"{label}: no directory {os.path.dirname(path)}")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise ScenarioError(f"{label}: the directory {os.path.dirname(path) or '.'} is not writable")


def make_directory(path: str) -> list[str]:
    """os.makedirs(path); returns the directories it made, outermost first (for
    remove_directories if the run is refused after all)."""
    made = []
    p = os.path.abspath(path)
    while not os.path.exists(p):
        made.append(p)
        p = os.path.dirname(p)
    os.makedirs(path, exist_ok=True)
    return made[::-1]


def remove_directories(made: list[str]) -> None:
    """Remove what make_directory made, innermost first, each only if it is still empty."""
    for d in reversed(made):
        try:
            os.rmdir(d)
        except OSError:
            return
