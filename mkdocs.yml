# The reference: docs/*.md and the API reference generated from the docstrings (`make docs`, strict: a warning
# fails the build).
site_name: symnav
docs_dir: docs
site_dir: site
strict: true
nav:
  - Architecture: architecture.md
  - Command line: cli.md
  - Policies: policies.md
  - Python API: api.md
  - Training: training.md
  - Experiments: experiments.md
  - Robot: robot.md
  - Reliability: reliability.md
  - Performance: performance.md
  - Planner: planner.md
  - Design: design.md
  - Background: background.md
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: true
