"""The paper's road scenarios on SUMO: the bundled networks and how to rebuild them."""
