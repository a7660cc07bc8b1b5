"""A user's ``.sumocfg`` read as SUMO reads it: its options checked against the installed SUMO, its
begin and end, its GUI-only options (dropped from a copy for ``sumo``), its files.

The options SUMO knows come from the installed SUMO itself (``sumo --save-template`` with
``--save-commented``: every option with its section, type and synonyms; its ``gui_only`` section
lists the options that only ``sumo-gui`` acts on; an option that only ``sumo-gui --save-template``
lists, such as ``osg-view`` in a build with OpenSceneGraph, is GUI-only too), read once per
process. SUMO takes any element with a ``value`` attribute as an option, under a section or not,
and refuses one it does not know.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from ..config import MAX_STEPS
from .networks import sumo_binary
from .routes import ScenarioError
from .xmlfiles import file_problem, open_xml

__all__ = ["Sumocfg", "SumoOptionTable", "option_table", "parse_time", "read_sumocfg",
           "run_window", "written_copy"]

GUI_SECTION = "gui_only"


@dataclass(frozen=True)
class SumoOptionTable:
    """The installed SUMO's options: canonical name -> (section, type), and every synonym."""

    version: str
    options: dict[str, tuple[str, str]]
    synonyms: dict[str, str]  # synonym -> canonical name

    def canonical(self, name: str) -> str | None:
        return name if name in self.options else self.synonyms.get(name)

    def gui_only(self, name: str) -> bool:
        return self.options[name][0] == GUI_SECTION

    def is_file(self, name: str) -> bool:
        return self.options[name][1] == "FILE"


def _template(binary: str) -> str | None:
    """``binary --save-template`` with its comments, or None where it cannot run."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "template.xml"
        try:
            subprocess.run([sumo_binary(binary), "--save-template", str(out), "--save-commented",
                            "true"], capture_output=True, check=True, timeout=60)
            return out.read_text(encoding="utf-8")
        except (OSError, subprocess.SubprocessError):
            return None


def _read_template(text: str, options: dict[str, tuple[str, str]], synonyms: dict[str, str],
                   section_of_new: str | None) -> None:
    """Add a template's options (``section_of_new``: the section given to options not known yet)."""
    # its comments quote option names with "--", which XML forbids inside a comment
    root = ET.fromstring(re.sub(r"<!--.*?-->", "", text, flags=re.S))
    for section in root:
        for opt in section:
            if opt.tag not in options:
                options[opt.tag] = (section_of_new or section.tag, opt.get("type", ""))
            for syn in opt.get("synonymes", "").split():
                synonyms.setdefault(syn, opt.tag)


@lru_cache(maxsize=1)
def option_table() -> SumoOptionTable:
    """The options of the installed ``sumo``, and as GUI-only those that only ``sumo-gui`` knows:
    one ``--save-template`` call of each, about 0.3 s."""
    text = _template("sumo")
    if text is None:
        raise ScenarioError(f"sumocfg: cannot list the options of {sumo_binary('sumo')}")
    version = re.search(r"Eclipse SUMO sumo (\S+)", text)
    options: dict[str, tuple[str, str]] = {}
    synonyms: dict[str, str] = {}
    _read_template(text, options, synonyms, None)
    gui = _template("sumo-gui")
    if gui is not None:
        _read_template(gui, options, synonyms, GUI_SECTION)
    return SumoOptionTable(version.group(1) if version else "?", options, synonyms)


_TIME = re.compile(r"^(?:(\d+):)?(\d+):(\d+):(\d+(?:\.\d*)?)$")


def parse_time(text: str) -> float:
    """A SUMO time value in seconds: ``54000``, ``54000.5``, ``15:00:00`` or ``1:15:00:00``
    (days, hours, minutes, seconds); ValueError otherwise (SUMO refuses ``15:00``, say)."""
    text = text.strip()
    m = _TIME.match(text)
    if m:
        d, h, mi, s = m.groups()
        return int(d or 0) * 86400 + int(h) * 3600 + int(mi) * 60 + float(s)
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(text)
    return value


@dataclass(frozen=True)
class Sumocfg:
    """A ``.sumocfg``'s options (canonical names, values as written) and what follows from them."""

    path: Path
    options: dict[str, str]
    gui_only: tuple[str, ...]  # as written (a synonym stays a synonym)
    begin: float = 0.0
    end: float | None = None  # None: no end (SUMO's -1)
    written_names: dict[str, str] = field(default_factory=dict)  # canonical -> as written

    def files(self, option: str) -> tuple[Path, ...]:
        """The files an option lists (comma or space separated), absolute: SUMO resolves them
        relative to the configuration's folder."""
        value = self.options.get(option, "")
        names = [n for n in value.replace(" ", ",").split(",") if n]
        return tuple(Path(os.path.abspath(self.path.parent / n)) for n in names)

    def step_length(self) -> float | None:
        value = self.options.get("step-length")
        return None if value is None else parse_time(value)


def read_sumocfg(path: Path) -> Sumocfg:
    """Read and check ``path``: well-formed, every option known to the installed SUMO, begin and
    end times SUMO accepts, begin before end. Each problem is a ScenarioError ``sumocfg: ...``."""
    problem = file_problem(path)
    if problem:
        raise ScenarioError(f"sumocfg: {problem}")
    try:
        with open_xml(path) as stream:
            root = ET.parse(stream).getroot()
    except ET.ParseError as exc:
        raise ScenarioError(f"sumocfg: {path} is not valid XML: {exc}") from None
    table = option_table()
    options: dict[str, str] = {}
    written: dict[str, str] = {}
    gui: list[str] = []
    for el in root.iter():
        if el is root or el.get("value") is None:
            continue
        name = table.canonical(el.tag)
        if name is None:
            raise ScenarioError(f"sumocfg: {path.name}: option {el.tag!r} is not known to the "
                                f"installed SUMO {table.version} (sumo and sumo-gui refuse it)")
        options[name], written[name] = el.get("value", ""), el.tag
        if table.gui_only(name):
            gui.append(el.tag)
    times: dict[str, float] = {}
    for key in ("begin", "end"):
        if key in options:
            try:
                times[key] = parse_time(options[key])
            except ValueError:
                raise ScenarioError(f"sumocfg: {path.name}: {key} {options[key]!r} is not a SUMO "
                                    "time (seconds, HH:MM:SS or D:HH:MM:SS)") from None
    begin, end = times.get("begin", 0.0), times.get("end")
    if begin < 0:
        raise ScenarioError(f"sumocfg: {path.name}: begin {options['begin']!r} is negative")
    if end is not None and end < 0:
        end = None  # SUMO's -1: no end
    if end is not None and end <= begin:
        raise ScenarioError(f"sumocfg: {path.name}: end {options['end']!r} is not after begin "
                            f"{options.get('begin', '0')!r}")
    return Sumocfg(path, options, tuple(gui), begin, end, written)


def run_window(duration: float, duration_set: bool, T_r: float,
               sumocfg: Sumocfg | None) -> tuple[float, int]:
    """The run's begin [s, SUMO's time] and its number of steps: from the sumocfg's begin, until
    ``begin + sim.duration`` or the sumocfg's end, whichever comes first; with ``sim.duration``
    not set in the config and an end, until the end. An end that would make the run longer than
    :data:`~sumo_cfs.config.MAX_STEPS` steps is a ScenarioError (a run must end)."""
    if sumocfg is None:
        return 0.0, int(round(duration / T_r))
    begin, end = sumocfg.begin, sumocfg.end
    span = duration
    if end is not None:
        span = end - begin if not duration_set else min(duration, end - begin)
    steps = max(1, int(math.floor(span / T_r + 1e-9)))
    if steps > MAX_STEPS:
        raise ScenarioError(f"sumocfg: {sumocfg.path.name}: end {sumocfg.options['end']!r} makes "
                            f"{steps:.3g} steps of T_r = {T_r:g} s, more than {MAX_STEPS:.0e} "
                            "(set sim.duration)")
    return begin, steps


def written_copy(sumocfg: Sumocfg, dest: Path, drop: tuple[str, ...]) -> Path:
    """``sumocfg`` without the options ``drop`` (as written), into ``dest``; its file options made
    absolute, so that they name the same files from the copy's folder."""
    table = option_table()
    with open_xml(sumocfg.path) as stream:
        root = ET.parse(stream).getroot()
    for parent in list(root.iter()):
        for el in list(parent):
            if el.get("value") is None:
                continue
            if el.tag in drop:
                parent.remove(el)
                if parent is not root and not len(parent):
                    root.remove(parent)  # SUMO would read an empty section as an option
                continue
            name = table.canonical(el.tag)
            if name is not None and table.is_file(name) and el.get("value"):
                parts = [p for p in el.get("value", "").replace(" ", ",").split(",") if p]
                el.set("value", ",".join(os.path.abspath(sumocfg.path.parent / p) for p in parts))
    ET.ElementTree(root).write(dest, encoding="UTF-8", xml_declaration=True)
    return dest
