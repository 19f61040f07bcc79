site_name: motionforce
site_description: Robust and adaptive robust motion/force control of holonomic and nonholonomic mechanical systems
docs_dir: docs
site_dir: site
# The pages link to each other by relative paths; `mkdocs build --strict` fails on any that
# does not resolve, and on every other warning.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
exclude_docs: |
  hooks/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.suggest

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

hooks:
  - docs/hooks/config_reference.py
  - docs/hooks/docstring_roles.py
  - docs/hooks/table_pipes.py

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            extensions:
              - docs/hooks/griffe_runtime.py:RuntimeDocs
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_symbol_type_heading: true
            members_order: source
            merge_init_into_class: true
            show_if_no_docstring: false
            filters: ["!^_"]

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - Configuration: guide/configuration.md
      - Built-in plants: guide/plants.md
      - Loop modes: guide/loop-modes.md
      - Integrators: guide/integrators.md
      - Signals: guide/signals.md
      - Results and files: guide/files.md
      - Tables, figures and progress: results.md
      - Studies: guide/studies.md
      - "Which law to pick: the laws compared": comparison.md
      - Stepping in real time: guide/realtime.md
      - The controller as a component: guide/controller.md
      - The controller in MuJoCo, Drake and python-control: mujoco.md
      - Your own plant: guide/own-plant.md
      - A robot from its URDF: guide/urdf.md
      - A robot on a wheeled base: guide/wheeled-base.md
      - "Real robots: tool paths, the UR5 on a table, speed": robots.md
      - The command line: guide/cli.md
  - Theory:
      - The control laws: theory/laws.md
      - The bounds c1..c5: theory/bounds.md
      - The theorems' checks: theory.md
      - What the tests check: theory/tests.md
      - Errata of the paper: errata.md
  - Conventions: conventions.md
  - The paper's scenarios: scenarios.md
  - Performance: performance.md
  - Errors: errors.md
  - API reference: api.md
  - Contributing: contributing.md
  - Changelog: changelog.md
