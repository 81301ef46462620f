"""The units of a fleet: recordings named by a folder, a glob or a list file, each named."""
from __future__ import annotations

import glob
import hashlib
import os
import re
from dataclasses import dataclass
from typing import Iterable, Optional

# What triax reads: text tables, .npy, and the flight logs (compressed text too).
RECORDING_SUFFIXES = (".csv", ".tsv", ".txt", ".dat", ".npy", ".ulg", ".bin", ".log", ".bag", ".db3", ".mcap")
COMPRESSED_SUFFIXES = (".gz", ".zst", ".bz2", ".lz4", ".xz")


class FleetInputError(ValueError):
    """INPUTS that name no recording, or two recordings with one unit name."""


@dataclass(frozen=True)
class Unit:
    name: str
    path: str


def _is_recording(name: str) -> bool:
    lower = name.lower()
    for z in COMPRESSED_SUFFIXES:
        if lower.endswith(z):
            lower = lower[: -len(z)]
            break
    return lower.endswith(RECORDING_SUFFIXES)


def _list_file_entries(path: str) -> Optional[list[str]]:
    """The paths a list file names (one per line, # comments), or None when `path` is not one:
    a recording's first line is a header or numbers, not the name of an existing file."""
    base = os.path.dirname(os.path.abspath(path))
    try:
        with open(path, encoding="utf-8") as f:
            lines = [line.strip() for line in f]
    except (UnicodeDecodeError, OSError):
        return None
    entries = [line for line in lines if line and not line.startswith("#")]
    if not entries:
        return None
    resolve = lambda p: p if os.path.isabs(p) else os.path.join(base, p)  # noqa: E731
    if not os.path.isfile(resolve(entries[0])):
        return None
    missing = [(k + 1, e) for k, e in enumerate(lines) if e and not e.startswith("#") and not os.path.isfile(resolve(e))]
    if missing:
        line, entry = missing[0]
        raise FleetInputError(f"{path}:{line}: {entry!r} is not a file (a list file names one recording per line)")
    return [resolve(e) for e in entries]


def expand_inputs(inputs: Iterable[str]) -> list[str]:
    """Recording paths from folders (their recordings, not recursing), globs and list files."""
    paths: list[str] = []
    for item in inputs:
        if os.path.isdir(item):
            found = sorted(os.path.join(item, n) for n in os.listdir(item) if _is_recording(n))
            if not found:
                raise FleetInputError(f"{item}: the folder holds no recording ({', '.join(RECORDING_SUFFIXES)})")
            paths += found
        elif os.path.isfile(item):
            listed = _list_file_entries(item) if item.lower().endswith((".txt", ".list", ".lst")) else None
            paths += listed if listed is not None else [item]
        elif glob.has_magic(item):
            found = sorted(p for p in glob.glob(item) if os.path.isfile(p))
            if not found:
                raise FleetInputError(f"{item}: the pattern matches no file")
            paths += found
        else:
            raise FleetInputError(f"{item}: no such file, folder or pattern")
    return paths


def unit_name(path: str, unit_from: Optional[str] = None) -> str:
    """The file's stem (without .csv.gz and the like), or what --unit-from's regular expression
    matches in the path (its first group when it has one)."""
    if unit_from:
        m = re.search(unit_from, path)
        if not m:
            raise FleetInputError(f"{path}: --unit-from {unit_from!r} does not match the path")
        name = m.group(1) if m.groups() else m.group(0)
    else:
        name = os.path.basename(path)
        for z in COMPRESSED_SUFFIXES:
            if name.lower().endswith(z):
                name = name[: -len(z)]
                break
        name = os.path.splitext(name)[0]
    if not name or name in (".", "..") or "/" in name or "\0" in name:
        raise FleetInputError(f"{path}: the unit name {name!r} cannot name a file")
    return name


def units_of(inputs: Iterable[str], unit_from: Optional[str] = None) -> list[Unit]:
    """Every unit once, sorted by name; two files with one name are refused, naming both."""
    by_name: dict[str, str] = {}
    for path in expand_inputs(inputs):
        name = unit_name(path, unit_from)
        if name in by_name and os.path.abspath(by_name[name]) != os.path.abspath(path):
            raise FleetInputError(f"unit {name!r} is named by two files, {by_name[name]} and {path} "
                                  "(give --unit-from a pattern that tells them apart)")
        by_name[name] = path
    if not by_name:
        raise FleetInputError("no recordings given")
    return [Unit(n, by_name[n]) for n in sorted(by_name)]


def content_hash(path: str) -> str:
    """SHA-256 of the file's bytes: a re-run redoes a unit whose recording changed."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
