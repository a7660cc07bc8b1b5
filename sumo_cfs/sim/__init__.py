"""The co-simulation: the loop, the readers that turn SUMO's state into the planners' inputs
(signals, junctions, merges, stops) and, in :mod:`sumo_cfs.sim.sumo`, the SUMO adapter."""
