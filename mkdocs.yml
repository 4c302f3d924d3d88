site_name: brepmatch
site_description: Match the faces, edges and vertices of an updated CAD part to the original's
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
plugins:
  - search
  - offline
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            heading_level: 3
            members_order: source
            docstring_style: null
            show_signature_annotations: true
            separate_signature: true
validation:
  links:
    not_found: warn
    anchors: warn
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - How-to guides:
      - "What changed: diff, report, CI": changes.md
      - Assemblies and multi-body parts: bodies.md
      - FreeCAD: freecad.md
      - Viewer and renders: viewer.md
      - Speed, service, clusters: speed.md
  - Reference:
      - Command line: reference/cli.md
      - Python API: reference/api.md
      - File formats: formats.md
      - Environment variables: reference/environment.md
      - Dependencies: dependencies.md
  - Explanation:
      - How it works: how-it-works.md
      - Features and patterns: features.md
      - Other frames and encodings: registration.md
      - Architecture: architecture.md
  - Research:
      - Datasets: datasets.md
      - Evaluation: evaluation.md
      - Learned matcher: learned-matcher.md
      - Released Onshape pairs: released-pairs.md
      - Parasolid XT: xt.md
      - Benchmarks: benchmarks.md
