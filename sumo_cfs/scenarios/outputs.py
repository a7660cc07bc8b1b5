"""What a user's scenario makes SUMO write outside the run folder, and what the run changes in its
sumocfg: the lines ``validate`` and ``run`` print before SUMO starts (:func:`input_notes`).

SUMO writes an output file for every output option of the sumocfg (``fcd-output``,
``summary-output``, ``log``, ...: the installed SUMO's file options of its ``output`` and ``report``
sections, and the devices' output files), resolved relative to the sumocfg and prefixed with its
``output-prefix``; and for every detector or data element of an additional file that names a
``file`` (``output`` for a calibrator, ``dest`` for a timed event), resolved relative to that
additional file; ``stdout``, ``stderr`` and a ``host:port`` socket are no files. The run's own
``--tripinfo-output`` and ``--collision-output`` (into the run folder) replace the sumocfg's.
SUMO stops at its start where it cannot create one of these files (:func:`check_outputs`).
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path

from ..config import ScenarioConfig
from .routes import ScenarioError
from .sumocfg import Sumocfg, option_table, read_sumocfg
from .xmlfiles import file_problem, iter_xml

__all__ = ["additional_outputs", "check_outputs", "input_notes", "outside_files",
           "sumocfg_outputs"]

# the run's own outputs (sim/sumo/options.py), which replace the sumocfg's
REPLACED = {"tripinfo-output": "tripinfo.xml", "collision-output": "sumo_collisions.xml"}
# additional-file elements that write a file, and the attribute naming it
_WRITERS = {tag: "file" for tag in (
    "edgeData", "laneData", "edgeRelation", "tazRelation", "e1Detector", "inductionLoop",
    "instantInductionLoop", "e2Detector", "laneAreaDetector", "e3Detector", "entryExitDetector",
    "routeProbe", "vTypeProbe")} | {"calibrator": "output", "routeCalibrator": "output",
                                    "timedEvent": "dest"}


def _writes(name: str, section: str, kind: str) -> bool:
    """Whether a SUMO option names a file SUMO writes."""
    if kind == "FILE" and section in ("output", "report"):
        return not name.endswith("input-file") and not name.startswith("pedestrian.jupedsim")
    return name.endswith(".output") or (name.startswith("device.") and name.endswith(".file")
                                        and section != "fcd_replay_device")


def _is_stream(name: str) -> bool:
    """A name SUMO writes to without a file: its standard streams, or a ``host:port`` socket."""
    return name in ("stdout", "stderr") or re.fullmatch(r"[^/\\:]+:\d+", name) is not None


def _prefixed(path: Path, prefix: str) -> Path:
    """SUMO's ``output-prefix`` goes before the file's last path component."""
    return path.parent / f"{prefix}{path.name}" if prefix else path


def sumocfg_outputs(sumocfg: Sumocfg) -> list[tuple[str, Path]]:
    """(option, absolute path) of every file the sumocfg's options make SUMO write, the two the
    run replaces (:data:`REPLACED`) left out."""
    table = option_table()
    prefix = sumocfg.options.get("output-prefix", "")
    out = []
    for name, value in sumocfg.options.items():
        section, kind = table.options[name]
        if name in REPLACED or not value or not _writes(name, section, kind):
            continue
        for part in [p for p in value.replace(" ", ",").split(",") if p and not _is_stream(p)]:
            out.append((name, _prefixed(Path(os.path.abspath(sumocfg.path.parent / part)), prefix)))
    return out


def additional_outputs(files: tuple[Path, ...], prefix: str = "") -> list[tuple[str, Path]]:
    """(``<tag id=...>`` in file, absolute path) of every output an additional file declares."""
    out = []
    for path in files:
        if file_problem(path):
            continue  # the demand check names it
        try:
            for event, el, depth in iter_xml(path):
                attr = _WRITERS.get(el.tag)
                if (event == "end" and depth == 1 and attr and el.get(attr)
                        and not _is_stream(el.get(attr, ""))):
                    target = Path(os.path.abspath(path.parent / el.get(attr, "")))
                    out.append((f"<{el.tag} id={el.get('id', '?')!r}> in {path.name}",
                                _prefixed(target, prefix)))
        except (ET.ParseError, OSError):
            continue  # the demand check reports it
    return out


def outside_files(sumocfg: Sumocfg) -> list[tuple[str, Path]]:
    """(what, absolute path) of every file SUMO writes outside the run folder: the sumocfg's
    outputs, then its additional files'."""
    files = [(f"sumocfg {name}", path) for name, path in sumocfg_outputs(sumocfg)]
    prefix = sumocfg.options.get("output-prefix", "")
    return files + additional_outputs(sumocfg.files("additional-files"), prefix)


def _unwritable(path: Path) -> str | None:
    """Why SUMO cannot create or overwrite the file ``path``, or None."""
    if path.is_dir():
        return f"{path} is a folder"
    if not path.parent.is_dir():
        return f"its folder {path.parent} does not exist"
    if path.exists():
        return None if os.access(path, os.W_OK) else f"{path} is not writable"
    return None if os.access(path.parent, os.W_OK) else f"its folder {path.parent} is not writable"


def check_outputs(sumocfg: Sumocfg) -> None:
    """Each file of :func:`outside_files` can be created: SUMO stops at its start on one it
    cannot create (ScenarioError ``sumocfg (option): ...``)."""
    for what, path in outside_files(sumocfg):
        why = _unwritable(path)
        if why:
            where = what.removeprefix("sumocfg ")
            raise ScenarioError(f"sumocfg ({where}): SUMO cannot write {path}: {why}")


def input_notes(cfg: ScenarioConfig, config_path: Path, gui: bool | None) -> list[str]:
    """The ``sumo_cfs: note:`` / ``warning:`` lines about a user's sumocfg before SUMO starts:
    GUI-only options dropped (``gui`` None: by ``validate``, which does not know), outputs
    replaced, files SUMO writes outside the run folder (a warning where one exists already)."""
    if not cfg.sumocfg:
        return []
    try:
        sumocfg = read_sumocfg((config_path.parent / cfg.sumocfg).resolve())
    except ScenarioError:
        return []  # the checks report it
    lines = []
    keep = " (kept with --gui)" if gui is None else ""
    if not gui:
        lines += [f"sumo_cfs: warning: the sumocfg's GUI-only option {name!r} is dropped (it "
                  f"applies to sumo-gui only){keep}" for name in sumocfg.gui_only]
    for name, file in REPLACED.items():
        if sumocfg.options.get(name):
            lines.append(f"sumo_cfs: note: the sumocfg's {name} {sumocfg.options[name]} is not "
                         f"written: the run writes {file} into the run folder instead")
    for what, path in outside_files(sumocfg):
        if path.exists():
            lines.append(f"sumo_cfs: warning: SUMO overwrites {path} ({what}), outside the run "
                         "folder")
        else:
            lines.append(f"sumo_cfs: note: SUMO writes {path} ({what}), outside the run folder")
    return lines
