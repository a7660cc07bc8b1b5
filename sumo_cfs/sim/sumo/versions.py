"""The versions a run depends on, and the check that the SUMO actually running is the release of
the libsumo / traci package that talks to it.

The four SUMO packages (eclipse-sumo, libsumo, traci, sumolib) are pinned to one release, but an
environment can still mix them (a ``sumo`` binary of another release on ``PATH`` or in
``SUMO_HOME``). :func:`check_release` refuses a SUMO whose major.minor release differs from the
package's, and only warns for a different patch release.
"""

from __future__ import annotations

import re
import sys
from importlib import metadata

from .sumo_api import SumoError

PACKAGES = ("sumo-cfs", "eclipse-sumo", "libsumo", "traci", "sumolib")
_RELEASE = re.compile(r"(\d+)[._](\d+)[._](\d+)")  # 1.28.0, or v1_28_0 of a build from git


class VersionMismatchError(SumoError):
    """The running SUMO's release differs from its client package's in major.minor: one line."""


def package_versions() -> dict[str, str | None]:
    """Each of :data:`PACKAGES`' installed version (importlib.metadata), None if not installed."""
    out: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def release(text: str) -> tuple[int, int, int] | None:
    """The first ``X.Y.Z`` (or ``X_Y_Z``) in ``text`` (``"SUMO 1.28.0"``, ``"1.28.0"``), None
    without one."""
    m = _RELEASE.search(text)
    return None if m is None else (int(m[1]), int(m[2]), int(m[3]))


def check_release(running: str, package: str, client: str) -> str | None:
    """Compare the running SUMO's version string with the version of ``client``'s package
    (``libsumo`` or ``traci``): :class:`VersionMismatchError` if major.minor differ, a warning line
    (returned, for stderr) if only the patch does, None if they agree or one is unknown."""
    have, want = release(running), release(package)
    if have is None or want is None or have == want:
        return None
    said = (f"the running SUMO is {'.'.join(map(str, have))} but the {client} package is "
            f"{package}")
    if have[:2] != want[:2]:
        raise VersionMismatchError(f"{said}: install the same release of eclipse-sumo, libsumo, traci "
                              f"and sumolib (pip install eclipse-sumo=={package} "
                              f"libsumo=={package} traci=={package} sumolib=={package})")
    return f"sumo_cfs: warning: {said} (a different patch release)"


def checked_versions(running: str, client: str) -> dict[str, str | None]:
    """The manifest's versions after :func:`check_release` of the running SUMO against its
    ``client`` package (its warning printed on stderr)."""
    versions = package_versions()
    package = versions.get(client)
    if package is not None:
        warning = check_release(running, package, client)
        if warning:
            print(warning, file=sys.stderr)
    return {"sumo": running, **versions}
