"""The run's own SUMO outputs under their own names, whatever a user's sumocfg sets as
``output-prefix``: SUMO puts that prefix (its ``TIME`` replaced by the wall-clock time) before every
output file's name, the run's ``tripinfo.xml`` too, which the summary then would not find."""

from __future__ import annotations

from pathlib import Path

__all__ = ["OWN_OUTPUTS", "unprefix"]

OWN_OUTPUTS = ("tripinfo.xml", "sumo_collisions.xml", "ssm.xml")


def unprefix(folder: Path, names: tuple[str, ...] = OWN_OUTPUTS) -> None:
    """Rename the one ``<prefix><name>`` in ``folder`` to ``name``, for each ``name`` missing there
    (SUMO has closed its outputs)."""
    for name in names:
        if (folder / name).exists():
            continue
        found = [p for p in folder.glob(f"*{name}") if p.is_file()]
        if len(found) == 1:
            found[0].rename(folder / name)
