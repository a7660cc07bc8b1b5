"""``python -m sumo_cfs``: the same as the ``sumo_cfs`` command."""

from .cli import main

main()
