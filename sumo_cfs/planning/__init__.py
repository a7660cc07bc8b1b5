"""The planning core: CFS-DMPC (Zhou & Liu, ICRA 2021) and its baselines. Imports nothing from SUMO."""
