# The project's documentation: `make docs` builds it into site/ (tests/unit/test_docs_build.py
# builds it with --strict, so a warning fails the suite). The API reference is generated from
# the docstrings by mkdocstrings, which reads the sources statically (nothing is imported or
# compiled).
site_name: dlsik
site_description: Singularity-robust inverse kinematics by damped least squares
docs_dir: docs
site_dir: site
theme:
  name: mkdocs
validation:
  # links between pages are checked by tests/unit/test_docs_citations.py, which also knows the
  # pages that other parts of the project add (servo, reproduction, viewer, reach)
  links:
    not_found: info
    anchors: info
    unrecognized_links: info
  omitted_files: info
  absolute_links: info
nav:
  - Home: index.md
  - Theory: theory.md
  - Architecture: architecture.md
  - Benchmarks: benchmarks.md
  - Notation: notation.md
  - Robot files (URDF, xacro): robot_files.md
  - Servo step: servo.md
  - Collision geometry: collision.md
  - Kinematic trees: trees.md
  - Every IK solution: ik_all.md
  - Reproduction: reproduction.md
  - Viewer: viewer.md
  - Workspace maps: reach.md
  - Fuzzing: fuzzing.md
  - Supported versions: compat.md
  - API reference:
      - Overview: api/index.md
      - Robot models: api/model.md
      - Geometry: api/geometry.md
      - Position IK: api/ik.md
      - Singular values: api/singular.md
      - Damping: api/damping.md
      - Inverse: api/inverse.md
      - Tracking (CLIK): api/clik.md
      - Trajectories and spatial: api/spatial.md
      - Errors: api/errors.md
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
