"""The SUMO bridge: pose conversion, the SUMO command line and the libsumo/TraCI session."""
