"""The bundled SUMO networks and the one documented way to rebuild them.

Every network lives in ``networks/<name>/`` at the top of the repository as plain-XML sources
(``<name>.nod.xml``, ``<name>.edg.xml``) next to the generated ``<name>.net.xml``, which is
committed. :func:`build_all` regenerates every ``.net.xml`` in place (the CLI's
``sumo_cfs networks build``); :func:`netconvert_command` gives the exact argv.

``highway``
    One edge ``highway`` from (-100, 0) to (3000, 0), three 4 m lanes, lane centres y = -4, 0, +4
    (``highway_0`` = SUMO index 0 = rightmost, ``highway_1``, ``highway_2``), 60 m/s. It starts at
    x = -100 rather than 0 so that a vehicle whose centre is at x = 0 (SUMO position = front
    bumper = centre + 1.9 m) is well inside the lane; one edge keeps every route trivial.
``open``
    Free space for the unstructured-road scenario: one short edge ``far`` from (-500, -500) to
    (-400, -500) and nothing within 400 m of the origin (SUMO needs a network).
``intersection``
    Four-way all-way stop ``C`` at (0, 25), arms of 200 m from the centre, one 4 m lane per
    direction: ``S2C``/``C2N`` at x = +2, ``N2C``/``C2S`` at x = -2, ``W2C``/``C2E`` at y = 23,
    ``E2C``/``C2W`` at y = 27, 20 m/s. Internal lanes are kept; right, straight and left turns
    from every approach, no U-turns.

netconvert writes a timestamp and the absolute file paths into the header comment of its output,
and has no option to leave them out (``--write-metadata`` only moves them into a
``<metadata>`` element). :func:`build_network` therefore rewrites that comment: the timestamp
is dropped and file paths are reduced to their base names, so a rebuild with the same netconvert
version is byte-identical to the committed file.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

BUNDLED_NETWORKS_DIR: Path = Path(__file__).resolve().parents[2] / "networks"
"""The repository's ``networks/`` folder (sources and committed ``.net.xml`` files)."""

# Options shared by every bundled network. All are spelled out, defaults included, so the
# command line documents the build completely.
_COMMON_OPTIONS: tuple[str, ...] = (
    "--offset.disable-normalization", "true",  # keep coordinates as written (negative x, y)
    "--no-turnarounds", "true",  # no U-turn connections
    "--no-internal-links", "false",  # keep internal lanes: moveToXY inside junctions needs them
)  # fmt: skip


@dataclass(frozen=True)
class _NetworkSpec:
    # (netconvert input option, file suffix) of every plain-XML source, and extra options.
    sources: tuple[tuple[str, str], ...] = (("--node-files", "nod.xml"), ("--edge-files", "edg.xml"))
    options: tuple[str, ...] = ()


_NETWORKS: dict[str, _NetworkSpec] = {
    "highway": _NetworkSpec(),
    "intersection": _NetworkSpec(),
    "open": _NetworkSpec(),
}

NETWORK_NAMES: tuple[str, ...] = tuple(_NETWORKS)
"""Names of the bundled networks, in build order."""


def _exe(name: str) -> str:
    return name + ".exe" if sys.platform == "win32" else name


def sumo_binary(name: str = "sumo") -> str:
    """Path of a SUMO executable (``sumo``, ``netconvert``, ...).

    Prefers the binaries of the ``eclipse-sumo`` wheel (``sumo.SUMO_HOME/bin``), whose version
    matches the installed libsumo; then ``$SUMO_HOME/bin``; then ``PATH``. The console scripts
    the wheel puts on ``PATH`` are Python wrappers around the same binaries.
    """
    candidates: list[Path] = []
    try:
        import sumo  # the eclipse-sumo wheel

        candidates.append(Path(sumo.SUMO_HOME) / "bin" / _exe(name))
    except ImportError:
        pass
    if os.environ.get("SUMO_HOME"):
        candidates.append(Path(os.environ["SUMO_HOME"]) / "bin" / _exe(name))
    for candidate in candidates:
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return str(candidate)
    found = shutil.which(name)
    if found:
        return found
    raise FileNotFoundError(
        f"SUMO executable {name!r} not found: install the eclipse-sumo package, "
        "set SUMO_HOME or put it on PATH"
    )


def source_dir(name: str) -> Path:
    """Folder holding the plain-XML sources and the committed ``.net.xml`` of a network."""
    if name not in _NETWORKS:
        raise KeyError(f"unknown network {name!r}; bundled: {', '.join(NETWORK_NAMES)}")
    return BUNDLED_NETWORKS_DIR / name


def bundled_net(name: str) -> Path:
    """Path of the committed ``<name>.net.xml``."""
    return source_dir(name) / f"{name}.net.xml"


def netconvert_command(name: str, out: Path) -> list[str]:
    """The exact netconvert argv that builds network ``name`` into the file ``out``.

    Source paths are absolute, so the command runs from any working directory.
    """
    src = source_dir(name)
    spec = _NETWORKS[name]
    argv = [sumo_binary("netconvert")]
    for option, suffix in spec.sources:
        argv += [option, str(src / f"{name}.{suffix}")]
    argv += [*_COMMON_OPTIONS, *spec.options, "--output-file", str(Path(out))]
    return argv


_HEADER_RE = re.compile(r"<!--.*?-->", re.DOTALL)
_STAMP_RE = re.compile(r"generated on \S+ by ")
_FILE_OPTION_RE = re.compile(
    r'(<(?:node-files|edge-files|connection-files|type-files|output-file) value=")([^"]*)(")'
)


def _normalise_header(text: str, rename: dict[str, str] | None = None) -> str:
    """Drop the timestamp and directory parts from netconvert's header comment.

    ``rename`` maps file base names to the names to record instead (the temporary output file).
    """
    rename = rename or {}
    match = _HEADER_RE.search(text)
    if match is None or "<net " in text[: match.start()]:
        return text

    def basenames(m: re.Match[str]) -> str:
        names = (Path(f.strip()).name for f in m.group(2).split(","))
        files = ",".join(rename.get(n, n) for n in names)
        return m.group(1) + files + m.group(3)

    header = _STAMP_RE.sub("generated by ", match.group(0), count=1)
    header = _FILE_OPTION_RE.sub(basenames, header)
    return text[: match.start()] + header + text[match.end() :]


def build_network(name: str, out_dir: Path | str) -> Path:
    """Run netconvert for network ``name``; write ``out_dir/<name>.net.xml`` and return its path.

    The file is written atomically (a failed build leaves an existing file untouched) and its
    header comment is normalised (see the module docstring), so rebuilds are reproducible.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir / f"{name}.net.xml"
    fd, tmp_name = tempfile.mkstemp(prefix=f".{name}.", suffix=".net.xml", dir=out_dir)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        argv = netconvert_command(name, tmp)
        done = subprocess.run(argv, capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise RuntimeError(
                f"netconvert failed for {name!r} (exit {done.returncode}):\n"
                f"{' '.join(argv)}\n{done.stdout}{done.stderr}"
            )
        text = tmp.read_text(encoding="utf-8")
        text = _normalise_header(text, rename={tmp.name: out.name})
        tmp.write_text(text, encoding="utf-8", newline="\n")
        tmp.chmod(0o644)  # mkstemp creates 0600; the committed files are world-readable
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    return out


def build_all(out_dir: Path | str | None = None) -> list[Path]:
    """Rebuild every bundled network; by default in place, i.e. next to its sources."""
    built = []
    for name in NETWORK_NAMES:
        target = source_dir(name) if out_dir is None else Path(out_dir)
        built.append(build_network(name, target))
    return built
