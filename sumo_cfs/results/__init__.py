"""Run outputs: CSV tables written atomically, and the metrics computed from a run."""
