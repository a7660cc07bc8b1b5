"""The paper's comparisons (Zhou & Liu, ICRA 2021, Tables I-III), re-run."""
