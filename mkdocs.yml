site_name: gridplan_ompl
site_description: Grid planners for OMPL, with FCL validity, TOPP-RA trajectories and benchmark studies
docs_dir: docs
# A relative site_url-free build: the site opens from file:// as well as from a server.
use_directory_urls: false
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo

nav:
  - Home: index.md
  - Tutorial:
      - Your own map: tutorial/your-own-map.md
  - Guides:
      - OMPL scripts: guides/ompl-scripts.md
      - Objectives and goals: guides/objectives-and-goals.md
      - 'Objectives: measured': guides/objectives-measurements.md
      - ompl.tools.Benchmark and studies: guides/benchmark.md
      - Worlds: guides/worlds.md
      - MovingAI benchmarks: guides/movingai.md
      - ROS bags: guides/ros-bags.md
      - Trajectories (TOPP-RA): guides/trajectories.md
      - Simulation (MuJoCo): guides/simulation.md
      - Gazebo: guides/gazebo.md
      - Dask and resuming: guides/dask-and-resume.md
      - Command-line conventions: guides/command-line.md
  - Design notes: design.md
  - Measured figures: measured.md
  - Mutation testing: mutation-testing.md
  - API reference:
      - gridplan_ompl: api/index.md
      - planners: api/planners.md
      - grid: api/grid.md
      - collision: api/collision.md
      - world: api/world.md
      - trajectory: api/trajectory.md
      - simulation: api/simulation.md
      - benchmark: api/benchmark.md
      - runs: api/runs.md
      - export: api/export.md
      - cli: api/cli.md
      - Foundations: api/foundations.md

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences
  - pymdownx.snippets:
      # Examples are included from the files the tests run, never copied.
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: ["."]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            heading_level: 2
            filters: ["!^_"]
            show_if_no_docstring: true

# Every broken link or anchor fails the strict build.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
