"""SUMO's XML input files as the project reads them: plain or gzipped (SUMO reads both, whatever the
name), streamed element by element so that memory stays bounded by the largest element."""

from __future__ import annotations

import gzip
import stat
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from pathlib import Path
from typing import IO

__all__ = ["file_problem", "open_xml", "iter_xml"]

_GZIP_MAGIC = b"\x1f\x8b"


def file_problem(path: Path) -> str | None:
    """Why ``path`` cannot be read as an input file (``no such file ...`` or ``... is not a
    regular file``), or None. A device, FIFO or folder would block or fail inside SUMO."""
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        return f"no such file {path}"
    except OSError as exc:
        return f"{path} cannot be read: {exc.strerror}"
    if not stat.S_ISREG(mode):
        return f"{path} is not a regular file"
    return None


def open_xml(path: Path) -> IO[bytes]:
    """``path`` opened for reading, decompressed if it is gzipped (by its first two bytes)."""
    with open(path, "rb") as probe:
        gzipped = probe.read(2) == _GZIP_MAGIC
    return gzip.open(path, "rb") if gzipped else open(path, "rb")


def iter_xml(path: Path, depth: int = 1) -> Iterator[tuple[str, ET.Element, int]]:
    """``(event, element, depth)`` for the ``start`` and ``end`` events of ``path``'s elements down
    to ``depth`` below the root (the root is depth 0), deeper elements complete on their parent's
    ``end``. An element is cleared after its ``end`` event: keep what you need from it at once.
    Raises ``ET.ParseError`` (also for a broken gzip stream) and ``OSError``."""
    level = -1
    root: ET.Element | None = None
    with open_xml(path) as stream:
        try:
            for event, el in ET.iterparse(stream, events=("start", "end")):
                if event == "start":
                    level += 1
                    if root is None:
                        root = el
                    if level <= depth:
                        yield event, el, level
                    continue
                if level <= depth:
                    yield event, el, level
                    if level == 1 and root is not None:
                        root.clear()  # drops the finished child (and its subtree) from the root
                level -= 1
        except (EOFError, gzip.BadGzipFile) as exc:
            raise ET.ParseError(f"broken gzip data: {exc}") from None
