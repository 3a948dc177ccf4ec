# The documentation site: `.venv/bin/mkdocs serve` (http://127.0.0.1:8000) or `.venv/bin/mkdocs build --strict`
# (into site/, ignored). The reference pages of the configs and of the CLI, and the Studies section (every
# research/*/README.md), are made at build time by docs/hooks.py.
site_name: cpgctl
site_description: Neurodynamic sensory-motor phase binding (CPG-RBF) on a MuJoCo hexapod, reproduced
docs_dir: docs
exclude_docs: |
  hooks.py
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocs-jupyter:
      include: ["examples/*.ipynb"]
      execute: false
      include_source: true
theme:
  name: material
  font: false          # no web fonts fetched when a page is opened
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.highlight
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - attr_list
  - pymdownx.superfences
  - pymdownx.highlight
validation:
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Guide:
      - guide/install.md
      - guide/quickstart.md
      - guide/configs.md
      - guide/commands.md
      - guide/logs.md
      - guide/sweeps.md
      - guide/frequency-adaptation.md
      - guide/robustness.md
      - guide/gaits.md
      - guide/robot.md
      - guide/choices.md
  - Reference:
      - reference/guarantees.md
      - reference/log-schema.md
      - reference/config.md
      - reference/shipped-configs.md
      - reference/cli.md
      - api.md
      - reference/code.md
      - protocol.md
  - Examples:
      - examples/quickstart.ipynb
  - Results: results.md
  - Performance: performance.md
  - MuJoCo Warp: warp.md
  - Studies:
      - studies/index.md
