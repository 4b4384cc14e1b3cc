# The documentation site: `make docs` builds it (strict: any warning fails) into build/site/; `make test` runs it.
site_name: planlearn
site_description: Robot learning constrained by planning and reasoning — the two systems of Sammut, Sheh & Yik in MuJoCo
docs_dir: docs
site_dir: build/site
use_directory_urls: false  # build/site/index.html opens from the file system, every link works without a server
strict: true

exclude_docs: |
  hooks/

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - search.highlight

hooks:
  - docs/hooks/cli_reference.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            filters: public
            members_order: [__all__, source]
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            heading_level: 2

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - pymdownx.details
  - pymdownx.superfences
  - toc:
      permalink: true

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started:
      - Install: getting-started/install.md
      - Quickstart: getting-started/quickstart.md
  - Tutorials:
      - Your own robot: own-robot.md
      - Your own controller: tutorials/own-controller.md
      - Cloning a tree on your fields: tutorials/clone-on-your-fields.md
      - The real robot: hardware.md
      - The rover on ROS 2: ros2.md
  - How-to:
      - Gait recipes: how-to/gait.md
      - Terrain recipes: how-to/terrain.md
      - Videos, figures and the report: seeing.md
      - Weka, height maps, point clouds, the viewer: interop.md
      - Run on a Ray cluster: scale-out.md
      - Reproduce the benchmarks: how-to/benchmarks.md
  - Reference:
      - Command line: reference/cli.md
      - Python API:
          - planlearn: reference/api/planlearn.md
          - planlearn.gait: reference/api/gait.md
          - planlearn.terrain: reference/api/terrain.md
          - planlearn.envs: reference/api/envs.md
          - planlearn.hardware: reference/api/hardware.md
          - planlearn.ros: reference/api/ros.md
      - File formats:
          - reference/formats/index.md
          - Action domain (.domain): domain-language.md
          - Robot description (TOML): reference/formats/robot-description.md
          - Hardware robot file (TOML): reference/formats/hardware-robot-file.md
          - Step field (CSV): reference/formats/step-field-csv.md
          - Training examples (CSV): reference/formats/examples-csv.md
          - Tree model (JSON): reference/formats/tree-model-json.md
          - Evaluation (JSON): reference/formats/evaluation-json.md
          - Gait experiment (JSON): reference/formats/gait-experiment-json.md
      - Gymnasium environments: envs.md
      - The simulated biped: biped.md
      - The rover and its world: terrain.md
      - Validation, limits, resume: RELIABILITY.md
      - Modules: architecture.md
  - Explanation:
      - Plan, bounds, learn: explanation/plan-bounds-learn.md
      - The instructor and cloning: explanation/instructor-and-cloning.md
      - The envisaging rover: explanation/envisaging-rover.md
  - Results:
      - Gait: results/gait.md
      - Terrain: results/terrain.md
  - Development notes:
      - notes/index.md
      - Gait: notes/gait.md
      - Terrain: notes/terrain.md
      - How the settings' defaults were chosen: notes/settings.md
      - Benchmarks (make bench output): notes/benchmarks.md
