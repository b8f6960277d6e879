# The documentation site: `make docs` builds it into site/ (strict: a broken link, anchor or reference fails the
# build); `make docs-serve` serves it. Pages under envs/, physics/vehicles.md and reference/cli.md are generated from
# the code when the site builds (tools/docs_pages.py); results/ holds published runs (tools/publish_run.py).
site_name: aarb-gym
site_description: A benchmark where RL agents and classical controllers steer a car with its active anti-roll bars.
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
# A published run's report.md is included into its index.md (pymdownx.snippets), not a page of its own; the run pages
# are reached from results/index.md.
exclude_docs: |
  /results/*/report.md
  /results/leaderboard-*.md
not_in_nav: |
  /results/*/index.md
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.details
  - pymdownx.snippets:
      base_path: [docs]
      check_paths: true
plugins:
  - search
  - gen-files:
      scripts:
        - tools/docs_pages.py
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            allow_inspection: false
            docstring_style: null
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Environments:
      - envs/index.md
      - envs/Bump-v2.md
      - envs/DoubleBump-v2.md
      - envs/Bank-v2.md
      - envs/Crown-v2.md
      - envs/Corner-v2.md
      - envs/RoughRoad-v2.md
      - envs/Gust-v2.md
      - envs/Mixed-v2.md
  - Physics:
      - physics/model.md
      - physics/vehicles.md
      - physics/steering.md
      - physics/fidelities.md
      - physics/analysis.md
      - physics/conventions.md
      - physics/limitations.md
      - physics/reproduction.md
      - Reproduction report: reproduce/reproduction.md
  - Controllers:
      - controllers/baselines.md
      - controllers/your-own.md
  - Agents:
      - agents/training.md
      - agents/imitation-residual.md
      - agents/robust.md
      - agents/sweeps.md
      - agents/cluster.md
      - agents/rl-zoo3.md
  - Evaluation:
      - evaluation/protocol.md
      - evaluation/eval.md
      - evaluation/benchmark.md
  - Results:
      - results/index.md
      - results/leaderboard.md
  - Reference:
      - reference/cli.md
      - reference/api.md
      - changelog.md
  - Reliability: reliability.md
  - Development: development.md
