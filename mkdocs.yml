# The manual: `mkdocs build --strict` (CI, .ci/run) or `mkdocs serve`; needs the `docs`
# extra (pip install -e ".[docs]"; `dev` includes it). Pages: docs/; the results pages
# and the figures, configs and entry files they link to come from the repository
# itself (docs/tools/hooks.py).
site_name: VIMPPI for the RealAIGym double pendulum
site_description: >-
  MPPI with variational-integrator rollouts for the RealAIGym pendubot and acrobot: the
  controller, its faithful evaluation harness, the leaderboards and the results.
docs_dir: docs
site_dir: site
exclude_docs: |
  tools/
hooks:
  - docs/tools/hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest
validation:
  anchors: warn
  unrecognized_links: warn
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            heading_level: 2
            show_if_no_docstring: false
            # the project's docstrings describe related arguments together
            # ("kp, ki, kd, pid_dt: ..."), which Google style has no syntax for
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Guides:
      - The controller: guides/controller.md
      - Configuration reference: guides/configuration.md
      - Speed on CPU: guides/performance.md
      - Tuning: guides/tuning.md
      - Leaderboards and protocols: guides/leaderboards.md
      - The drop-in: guides/drop-in.md
      - Real hardware: guides/hardware.md
      - The hardware twin: guides/twin.md
      - AR-EAPO policies and training: guides/ar-eapo.md
      - More than one machine: guides/cluster.md
  - Results: results/README.md
  - Development: development.md
  - API reference:
      - Controller and configuration: reference/controller.md
      - Planner core: reference/planner.md
      - Around the planner: reference/around.md
      - Harness: reference/harness.md
      - Hardware twin: reference/twin.md
      - Leaderboards and tuning: reference/leaderboards.md
      - Benchmarks: reference/benchmarking.md
      - AR-EAPO policies: reference/ar_eapo.md
