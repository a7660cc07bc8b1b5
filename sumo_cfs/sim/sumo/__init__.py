"""The SUMO adapter: the one session over libsumo or TraCI, its typed API, SUMO's command line and
the errors SUMO raises as the project's own."""
