"""Starting SUMO for a session: input checks, the child process under TraCI and the connection to
it or to a running SUMO, and the errors a failed start raises (SUMO's first error line)."""

from __future__ import annotations

import contextlib
import io
import os
import shlex
import subprocess
from pathlib import Path
from typing import Any

from sumo_cfs.config import ConfigError
from sumo_cfs.sim.sumo.options import StderrRelay, SumoOptions, first_error_line
from sumo_cfs.sim.sumo.sumo_api import SumoError

_TRACI_CONNECT_TIMEOUT = 60.0  # s, for SUMO to open its TraCI port
_TRACI_CONNECT_POLL = 0.02  # s between connection attempts (traci.start waits 1 s)


def start_error(what: str, exc: BaseException, output: str, command: list[str]) -> SumoError:
    """SUMO's first error line as the message; the command and SUMO's whole output as detail."""
    reason = first_error_line(output, str(exc).strip() or type(exc).__name__)
    detail = f"{what}: {exc}\ncommand: {shlex.join(command)}\nSUMO's output:\n{output}"
    return SumoError(f"{what}: {reason}", detail=detail)


def check_connection(conn: Any) -> None:
    """Refuse, in one line, a ``conn`` that is no libsumo / traci connection (:class:`ConfigError`)
    and the traci module before ``traci.start`` (:class:`SumoError`)."""
    if not all(hasattr(conn, name) for name in ("simulation", "vehicle", "simulationStep")):
        raise ConfigError(f"conn={conn!r}: expected the libsumo module, the traci module or a "
                          f"traci connection, got {type(conn).__name__}")
    if getattr(conn, "__name__", "") == "traci" and not conn.isLoaded():
        raise SumoError("traci has no connection: call traci.start([...]) first")


def check_inputs(opts: SumoOptions) -> None:
    """Every input file SUMO is given exists and is a regular file (SUMO's own error names none of
    them clearly, and it blocks on a FIFO)."""
    from sumo_cfs.scenarios.xmlfiles import file_problem

    files = [opts.net_file, opts.sumocfg, *opts.route_files, *opts.additional_files]
    for f in files:
        problem = None if f is None else file_problem(Path(f))
        if problem:
            raise FileNotFoundError(f"SUMO input file: {problem}")


def connect_traci(traci: Any, port: int, host: str | None, label: str, errors: tuple) -> Any:
    """Connect ``traci`` to a SUMO already listening at ``host:port``."""
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # traci's "Retrying in ..." lines
            return traci.connect(
                port=port, numRetries=int(_TRACI_CONNECT_TIMEOUT / _TRACI_CONNECT_POLL),
                host=host or "localhost", waitBetweenRetries=_TRACI_CONNECT_POLL, label=label,
            )  # fmt: skip
    except (*errors, OSError) as exc:
        raise SumoError(f"could not connect to SUMO at {host or 'localhost'}:{port}: {exc}") from exc


def launch_traci(traci: Any, command: list[str], label: str, errors: tuple) -> Any:
    """Run ``command`` as a child SUMO on a free port and connect ``traci`` to it."""
    # traci.start() does the same with a fixed 1 s pause after the first failed connection
    # attempt (SUMO is never listening that early), i.e. every start takes > 1 s; polling every
    # 20 ms cuts that to the time SUMO needs to load. SUMO_HOME is set for the child the way
    # libsumo sets it for itself (else SUMO warns and disables XML validation).
    from sumolib.miscutils import getFreeSocketPort

    env = dict(os.environ)
    if not env.get("SUMO_HOME"):
        with contextlib.suppress(ImportError):
            import sumo

            env["SUMO_HOME"] = sumo.SUMO_HOME
    port = getFreeSocketPort()
    proc = subprocess.Popen([*command, "--remote-port", str(port)], env=env,
                            stderr=subprocess.PIPE)
    relay = StderrRelay(proc.stderr)
    chatter = io.StringIO()  # traci prints "Retrying in ..." lines while SUMO loads
    try:
        with contextlib.redirect_stdout(chatter):
            conn = traci.connect(
                port=port, numRetries=int(_TRACI_CONNECT_TIMEOUT / _TRACI_CONNECT_POLL),
                host="localhost", proc=proc, waitBetweenRetries=_TRACI_CONNECT_POLL, label=label,
            )  # fmt: skip
    except (*errors, OSError) as exc:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        raise start_error(f"SUMO could not start for TraCI (exit code {proc.returncode})",
                           exc, relay.held(), command) from exc
    relay.release()
    return conn
