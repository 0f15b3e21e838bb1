site_name: posekit
site_description: Rotations, quaternions and pose estimation in Python, exact at the singularities and fast for one call and for a million.
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - search.suggest
    - search.highlight
    - content.code.copy
    - toc.follow
  palette:
    - media: "(prefers-color-scheme: light)"
      scheme: default
      toggle:
        icon: material/brightness-7
        name: Dark mode
    - media: "(prefers-color-scheme: dark)"
      scheme: slate
      toggle:
        icon: material/brightness-4
        name: Light mode

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight:
      anchor_linenums: true
  - pymdownx.inlinehilite
  - pymdownx.superfences

extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            extensions:
              - scripts/griffe_runtime_names.py:RuntimeNames
            members_order: [__all__, source]
            filters: public
            show_root_heading: true
            show_root_full_path: true
            show_root_members_full_path: false
            show_object_full_path: false
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            merge_init_into_class: true
            heading_level: 2
            summary: true

nav:
  - Home: index.md
  - Chapter 1 Rotations:
      - rotations.md
      - euler-angles.md
  - Chapter 2 Lie groups:
      - lie-groups.md
      - su2.md
  - Chapter 3 Quaternions:
      - quaternions.md
      - slerp.md
  - Chapter 4 Pose estimation:
      - registration.md
      - camera.md
      - pnp.md
      - pnp-ransac.md
      - contours.md
      - p3p.md
      - roots.md
      - planes.md
  - Command line: cli.md
  - Gallery: gallery.md
  - Coming from scipy, ROS, OpenCV, transforms3d: coming-from.md
  - Errata: errata.md
  - Architecture: architecture.md
  - API reference:
      - api/index.md
      - posekit.rotation: api/rotation.md
      - posekit.quaternion: api/quaternion.md
      - posekit.euler: api/euler.md
      - posekit.lie: api/lie.md
      - posekit.transform: api/transform.md
      - posekit.interpolate: api/interpolate.md
      - posekit.camera: api/camera.md
      - posekit.robust: api/robust.md
      - posekit.plot: api/plot.md
      - posekit.estimate:
          - api/estimate/index.md
          - Registration and ICP: api/estimate/registration.md
          - P3P: api/estimate/p3p.md
          - PnP and RANSAC: api/estimate/pnp.md
          - Contours: api/estimate/contours.md
          - Planes: api/estimate/planes.md
          - Results: api/estimate/results.md
