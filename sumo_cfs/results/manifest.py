"""A run folder's manifest, ``manifest.json``: what makes a folder a complete run that can be
trusted, and the check of it (``sumo_cfs check``, ``batch --resume``).

It is the last file written into the partial folder, atomically (a temporary file renamed), just
before the folder is renamed into place. It records every other file of the folder with its size
and SHA-256, the SHA-256 of the resolved config (:func:`config_hash`), the seed, the versions of
the package and of SUMO (the running SUMO's ``simulation.getVersion()`` and the installed SUMO
packages) and the command line of the process. :func:`verify` finds a folder's first fault: no or
unreadable manifest, a listed file missing, of another size or of other content. Files added
later (a plot of the run, say) are not its concern.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

MANIFEST = "manifest.json"
FORMAT = 1
_BLOCK = 1 << 20

MARKER = ".sumo_cfs_run"  # in every run folder the writer makes: it may be replaced by a new run


def config_hash(config: dict) -> str:
    """SHA-256 of a resolved config (``model_dump(mode="json")``) as canonical JSON."""
    text = json.dumps(config, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(_BLOCK):
            h.update(block)
    return h.hexdigest()


def _files(folder: Path) -> dict[str, dict[str, Any]]:
    """Every regular file under ``folder`` but the manifest (relative POSIX path -> size, sha256)."""
    out = {}
    for path in sorted(p for p in folder.rglob("*") if p.is_file() and not p.is_symlink()):
        rel = path.relative_to(folder).as_posix()
        if rel != MANIFEST and not rel.startswith(f".{MANIFEST}"):
            out[rel] = {"size": path.stat().st_size, "sha256": file_digest(path)}
    return out


def write_manifest(folder: Path, info: dict[str, Any]) -> None:
    """``folder/manifest.json`` from ``info`` (config_sha256, seed, versions, command) and the
    folder's files, written to a temporary name and renamed (a reader never sees half of it)."""
    body = {"format": FORMAT, **info, "files": _files(folder)}
    tmp = folder / f".{MANIFEST}.tmp"
    with open(tmp, "w") as f:
        f.write(json.dumps(body, indent=1) + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, folder / MANIFEST)


def read_manifest(folder: Path) -> dict[str, Any]:
    """The manifest of ``folder``; ValueError with the reason if it is missing or unreadable."""
    try:
        body = json.loads((folder / MANIFEST).read_text())
    except FileNotFoundError:
        raise ValueError(f"no {MANIFEST} (not a complete run)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{MANIFEST} is unreadable: {getattr(exc, 'strerror', None) or exc}") \
            from None
    if not isinstance(body, dict) or body.get("format") != FORMAT or \
            not isinstance(body.get("files"), dict) or "summary.csv" not in body["files"]:
        raise ValueError(f"{MANIFEST} is not a run's manifest (format {FORMAT} listing summary.csv)")
    return body


def verify(folder: Path, config_sha256: str | None = None) -> str | None:
    """The first reason ``folder`` is not the complete, unchanged run its manifest describes (and,
    given ``config_sha256``, a run of that config); None if it is."""
    if not folder.is_dir():
        return "no run folder"
    try:
        body = read_manifest(folder)
    except ValueError as exc:
        return str(exc)
    if config_sha256 is not None and body.get("config_sha256") != config_sha256:
        return "a run of another config (its config hash differs from the batch's)"
    listed: dict[str, Any] = body["files"]
    for rel, entry in listed.items():
        path = folder / rel
        try:
            size = path.stat().st_size
        except OSError:
            return f"{rel} is missing"
        if not isinstance(entry, dict) or size != entry.get("size"):
            return f"{rel} has {size} bytes, the manifest says {entry.get('size')}"
        try:
            if file_digest(path) != entry.get("sha256"):
                return f"{rel} differs from the manifest (SHA-256)"
        except OSError as exc:
            return f"{rel} is unreadable: {exc.strerror}"
    return None


def check(path: Path) -> tuple[list[str], int]:
    """``sumo_cfs check``: the lines for the bad runs of a run folder or a batch folder (every run
    batch.json lists, against its config hash) and the number of runs checked; ValueError if
    ``path`` is neither."""
    if (path / "batch.json").is_file():
        try:
            runs = json.loads((path / "batch.json").read_text())["runs"]
            expected = [(str(r["id"]), config_hash(r["config"]) if r.get("config") else None)
                        for r in runs]
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
            raise ValueError(f"{path}: batch.json is not a batch's run list") from None
        checked = [(path / "runs" / rid, want) for rid, want in expected]
    elif path.is_dir() and any((path / f).is_file() for f in (MANIFEST, MARKER, "summary.csv")):
        checked = [(path, None)]
    else:
        raise ValueError(f"{path}: not a run folder (no {MANIFEST}, {MARKER} or summary.csv) nor "
                         "a batch folder (no batch.json)")
    bad = []
    for folder, want in checked:
        why = verify(folder, want)
        if why is not None:
            bad.append(f"{folder}: {why}")
    return bad, len(checked)
