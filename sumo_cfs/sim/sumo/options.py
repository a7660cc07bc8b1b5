"""SUMO's command line: every option the project passes to ``sumo`` / ``sumo-gui`` is built here.

:class:`SumoOptions` holds what varies between runs; :func:`build_command` turns it into the argv
given to ``libsumo.start`` or to the ``sumo``/``sumo-gui`` process that TraCI talks to. The fixed
options, and why (checked against ``sumo --help`` of SUMO 1.28 and the SUMO documentation):

``--collision.action warn``
    Collisions are reported (warning, ``--collision-output``, ``simulation.getCollisions()``) and
    nothing else happens. The default, ``teleport``, would move the follower away and hide the
    planner's failure. (Simulation/Safety: "warn: a warning is issued".)
``--collision.check-junctions true``
    Also check overlapping vehicle shapes on intersections; off by default, and without it
    collisions on the junction of the intersection scenario are never registered.
``--collision.mingap-factor 0``
    Only physical contact counts. The default ``-1`` uses the car-following model's factor
    (1 for Krauss): a gap below ``minGap`` (2.5 m) would already be a "collision".
    (Simulation/Safety: "When setting --collision.mingap-factor 0, only physical collisions (i.e.
    front and back bumper meet or overlap) are registered.")
``--random false``
    The seed decides: a user's sumocfg with ``random`` true would seed SUMO from the clock instead,
    and the same config and seed would no longer give the same run.
``--time-to-teleport -1``
    Never teleport a vehicle that has been stuck for a while (default 300 s): a standing
    controlled vehicle must stay where the planner left it. (``sumo --help``: "non-positive values
    disable teleporting".) ``--time-to-teleport.highways`` defaults to 0 (off) already.
``--no-step-log true``, ``--duration-log.disable true``
    No per-step console lines. Warnings are **not** silenced (``--no-warnings`` is never set): they
    report collisions, emergency braking and implausible moves.
``--start true``, ``--quit-on-end true`` (``sumo-gui`` only)
    Without ``--start`` the GUI waits for the play button before running the TraCI client's steps
    (eclipse-sumo/sumo#7719, #15487).

``--begin``, ``--step-length`` and ``--seed`` are always written out, so the argv documents the run
completely. With a user's ``.sumocfg`` (``-c``) the options given here override the file's values:
its ``time/step-length`` is replaced by ``T_r`` (``Sumocfg.step_length`` reads it, so that the
run can warn) and its begin by ``begin``. File lists are the exception: SUMO's ``--route-files``
and ``--additional-files`` on the command line *replace* the configuration's lists, so
:func:`build_command` passes the configuration's own files (read from its ``input`` section,
relative to the ``.sumocfg``) first and the extra ones after them: extra files add to the scenario.
``--remote-port`` is added by the session when it runs SUMO as a TraCI server.
"""

from __future__ import annotations

import itertools
import os
import sys
import tempfile
import threading
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sumo_cfs.scenarios.networks import sumo_binary

__all__ = ["SumoOptions", "build_command", "MANAGED_OPTIONS", "first_error_line", "stderr_captured",
           "StderrRelay", "sumocfg_files"]


def _path(value: Path | str | None) -> Path | None:
    return None if value is None else Path(value)


def _paths(values: Iterable[Path | str]) -> tuple[Path, ...]:
    if isinstance(values, (str, Path)):
        values = (values,)
    return tuple(Path(v) for v in values)


@dataclass(frozen=True, kw_only=True)
class SumoOptions:
    """What varies between SUMO runs; keyword-only, immutable.

    Attributes:
        net_file: the ``.net.xml`` (``-n``); may be omitted when ``sumocfg`` names one.
        route_files: route/demand files (``-r``), e.g. the background traffic.
        additional_files: additional files (``-a``): vTypes, detectors, ...
        sumocfg: a user's own ``.sumocfg`` (``-c``) instead of, or under, the files above (route
            and additional files given here are added to the configuration's; see the module).
        step_length: SUMO's step [s]; the planners' replanning period ``T_r``.
        seed: SUMO's random seed (``--seed``).
        lateral_resolution: ``--lateral-resolution`` [m]; ``None`` keeps the sublane model off
            (it costs about 40x per step, see the shared notes).
        begin: simulation begin time [s] (``--begin``).
        gui: run ``sumo-gui`` (needs the TraCI backend; libsumo cannot drive the GUI).
        collision_output: ``--collision-output`` file, if any.
        tripinfo_output: ``--tripinfo-output`` file, if any.
        extra_args: further SUMO options, appended last. Options that are set from the fields
            above (see :data:`MANAGED_OPTIONS`) are rejected: SUMO refuses an option given twice.
    """

    net_file: Path | None = None
    route_files: tuple[Path, ...] = ()
    additional_files: tuple[Path, ...] = ()
    sumocfg: Path | None = None
    step_length: float
    seed: int
    lateral_resolution: float | None = None
    begin: float = 0.0
    gui: bool = False
    collision_output: Path | None = None
    tripinfo_output: Path | None = None
    extra_args: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        # Normalise (str -> Path, list -> tuple) so that equal options compare equal.
        set_ = object.__setattr__
        set_(self, "net_file", _path(self.net_file))
        set_(self, "sumocfg", _path(self.sumocfg))
        set_(self, "collision_output", _path(self.collision_output))
        set_(self, "tripinfo_output", _path(self.tripinfo_output))
        set_(self, "route_files", _paths(self.route_files))
        set_(self, "additional_files", _paths(self.additional_files))
        if isinstance(self.extra_args, str):
            raise TypeError("extra_args must be a sequence of argv tokens, not one string")
        set_(self, "extra_args", tuple(str(a) for a in self.extra_args))

        if self.net_file is None and self.sumocfg is None:
            raise ValueError("SumoOptions needs a net_file or a sumocfg")
        if not (isinstance(self.step_length, (int, float)) and self.step_length > 0):
            raise ValueError(f"step_length must be a positive number of seconds, got {self.step_length!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative int, got {self.seed!r}")
        if self.lateral_resolution is not None and not self.lateral_resolution > 0:
            raise ValueError(f"lateral_resolution must be > 0 or None, got {self.lateral_resolution!r}")
        for p in (*self.route_files, *self.additional_files):
            if "," in str(p):
                raise ValueError(f"SUMO separates file lists with commas; rename {str(p)!r}")
        for token in self.extra_args:
            name = _option_name(token)
            if name in MANAGED_OPTIONS:
                raise ValueError(
                    f"extra_args must not set {token!r}: SUMO rejects an option given twice and "
                    f"build_command sets it already ({MANAGED_OPTIONS[name]})"
                )


# Every spelling (short form, synonym) of the options build_command writes, mapped to where the
# value comes from. extra_args may not repeat any of them.
MANAGED_OPTIONS: dict[str, str] = {
    "-c": "SumoOptions.sumocfg",
    "--configuration-file": "SumoOptions.sumocfg",
    "-n": "SumoOptions.net_file",
    "--net-file": "SumoOptions.net_file",
    "-r": "SumoOptions.route_files",
    "--route-files": "SumoOptions.route_files",
    "-a": "SumoOptions.additional_files",
    "--additional-files": "SumoOptions.additional_files",
    "-b": "SumoOptions.begin",
    "--begin": "SumoOptions.begin",
    "--step-length": "SumoOptions.step_length",
    "--seed": "SumoOptions.seed",
    "--srand": "SumoOptions.seed",
    "--random": "fixed: false",
    "--lateral-resolution": "SumoOptions.lateral_resolution",
    "--collision-output": "SumoOptions.collision_output",
    "--tripinfo-output": "SumoOptions.tripinfo_output",
    "--collision.action": "fixed: warn",
    "--collision.check-junctions": "fixed: true",
    "--collision.mingap-factor": "fixed: 0",
    "--time-to-teleport": "fixed: -1",
    "--no-step-log": "fixed: true",
    "--duration-log.disable": "fixed: true",
    "--no-duration-log": "fixed: --duration-log.disable true",
    "-S": "SumoOptions.gui",
    "--start": "SumoOptions.gui",
    "-Q": "SumoOptions.gui",
    "--quit-on-end": "SumoOptions.gui",
    "--remote-port": "the TraCI session",
}


def _option_name(token: str) -> str | None:
    if not token.startswith("-") or token[1:2].isdigit() or token == "-":
        return None  # a value (e.g. "-1"), not an option
    return token.split("=", 1)[0]


def _num(value: float) -> str:
    # Shortest repr that round-trips: 0.1 -> "0.1", 2 -> "2.0".
    return repr(float(value))


def _file(p: Path) -> str:
    return os.path.abspath(p)


def _sumocfg_value(sumocfg: Path, option: str) -> str | None:
    """An option's ``value`` in a ``.sumocfg`` (an ``<option value=.../>`` in any section), if set;
    None also for a file that is missing or not XML (SUMO reports that itself when it starts)."""
    from sumo_cfs.scenarios.xmlfiles import open_xml

    try:
        with open_xml(sumocfg) as stream:
            node = next(ET.parse(stream).getroot().iter(option), None)
    except (OSError, ET.ParseError):
        return None
    return None if node is None else node.get("value")


def sumocfg_files(sumocfg: Path, option: str) -> tuple[Path, ...]:
    """The files a ``.sumocfg`` lists under ``<option>`` (``route-files``, ``additional-files``),
    as absolute paths (SUMO resolves them relative to the configuration)."""
    value = _sumocfg_value(sumocfg, option) or ""
    names = [n for n in value.replace(" ", ",").split(",") if n]
    return tuple(Path(os.path.abspath(Path(sumocfg).parent / n)) for n in names)


def _file_list(opts: SumoOptions, option: str, extra: tuple[Path, ...]) -> str:
    own = sumocfg_files(opts.sumocfg, option) if opts.sumocfg is not None and extra else ()
    return ",".join([*(str(p) for p in own), *(_file(p) for p in extra)])


def build_command(opts: SumoOptions) -> list[str]:
    """The complete SUMO argv for ``opts`` (binary first); see the module docstring."""
    argv = [sumo_binary("sumo-gui" if opts.gui else "sumo")]
    if opts.sumocfg is not None:
        argv += ["-c", _file(opts.sumocfg)]
    if opts.net_file is not None:
        argv += ["-n", _file(opts.net_file)]
    if opts.route_files:
        argv += ["-r", _file_list(opts, "route-files", opts.route_files)]
    if opts.additional_files:
        argv += ["-a", _file_list(opts, "additional-files", opts.additional_files)]
    argv += [
        "--begin", _num(opts.begin),
        "--step-length", _num(opts.step_length),
        "--seed", str(opts.seed),
        "--random", "false",
        "--collision.action", "warn",
        "--collision.check-junctions", "true",
        "--collision.mingap-factor", "0",
        "--time-to-teleport", "-1",
        "--no-step-log", "true",
        "--duration-log.disable", "true",
    ]  # fmt: skip
    if opts.lateral_resolution is not None:
        argv += ["--lateral-resolution", _num(opts.lateral_resolution)]
    if opts.collision_output is not None:
        argv += ["--collision-output", _file(opts.collision_output)]
    if opts.tripinfo_output is not None:
        argv += ["--tripinfo-output", _file(opts.tripinfo_output)]
    if opts.gui:
        argv += ["--start", "true", "--quit-on-end", "true"]
    argv += list(opts.extra_args)
    return argv


# --- SUMO's output at start: its first error as one line ------------------------------------------
def first_error_line(output: str, fallback: str) -> str:
    """SUMO's first ``Error:`` line with its indented continuation lines, as one line."""
    lines = output.splitlines()
    for k, line in enumerate(lines):
        if line.startswith("Error:"):
            parts = [line.removeprefix("Error:").strip()]
            parts += [c.strip() for c in itertools.takewhile(lambda c: c[:1].isspace(), lines[k + 1:])]
            return " ".join(p for p in parts if p)
    return fallback


def stderr_captured(call: Callable[[], object], errors: tuple[type[BaseException], ...]) -> tuple[
        BaseException | None, str]:
    """Run ``call()`` with file descriptor 2 (where libsumo's SUMO prints) sent to a temporary file;
    returns its exception among ``errors`` (or None) and what SUMO printed. On success the output
    (warnings while loading) is passed on to stderr as SUMO printed it."""
    with tempfile.TemporaryFile() as log:
        sys.stderr.flush()
        saved = os.dup(2)
        os.dup2(log.fileno(), 2)
        failure: BaseException | None = None
        try:
            call()
        except errors as exc:
            failure = exc
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        log.seek(0)
        output = log.read().decode(errors="replace")
    if failure is None and output:
        sys.stderr.write(output)
        sys.stderr.flush()
    return failure, output


class StderrRelay:
    """A child SUMO's stderr, held back until it has started (its start errors become one line of
    ours), then passed on to our stderr line by line."""

    def __init__(self, pipe: Any) -> None:
        self._held: list[str] = []
        self._passing = False
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._pump, args=(pipe,), daemon=True)
        self._thread.start()

    def _pump(self, pipe: Any) -> None:
        for raw in iter(pipe.readline, b""):
            line = raw.decode(errors="replace")
            with self._lock:
                if self._passing:
                    sys.stderr.write(line)
                    sys.stderr.flush()
                else:
                    self._held.append(line)

    def release(self) -> None:
        """Pass on what SUMO printed so far, and everything after."""
        with self._lock:
            self._passing = True
            sys.stderr.write("".join(self._held))
            self._held.clear()

    def held(self, timeout: float = 2.0) -> str:
        """Everything SUMO printed (once it exited: to its end)."""
        self._thread.join(timeout)
        with self._lock:
            return "".join(self._held)
