site_name: sumo-cfs
site_description: SUMO co-simulation with distributed CFS-based model predictive planners (CFS-DMPC)
docs_dir: docs
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Overview: index.md
  - The method: method.md
  - Extensions: extensions.md
  - Usage:
      - Run and validate: usage/run.md
      - Your own scenario: usage/own-scenario.md
      - A SUMO config of your own: usage/sumocfg.md
      - Your own TraCI loop: usage/own-loop.md
      - Runs and their outputs: usage/runs.md
      - Mixed traffic: usage/mixed-traffic.md
      - Signals and junctions: usage/signals-and-junctions.md
      - Plot: usage/plot.md
      - Batch: usage/batch.md
      - Reproduce the paper: usage/reproduce.md
  - Networks: networks.md
  - Safety: safety.md
  - Recovery and hand-back: recovery.md
  - Networks you bring (the corpus):
      - The corpus and its judgement: corpus.md
      - Hand-backs and insertions: handbacks.md
      - Collisions: collisions.md
      - Speed: speed.md
      - Motorway jams and bridges: jams.md
  - Configuration: config.md
  - Performance: performance.md
  - Changelog: changelog.md
