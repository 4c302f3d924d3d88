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
  - How it works: how-it-works.md
  - Assemblies and multi-body parts: bodies.md
  - "What changed: diff, report, CI": changes.md
  - File formats: formats.md
  - FreeCAD: freecad.md
  - Architecture: architecture.md
  - Other frames and encodings: registration.md
  - Datasets: datasets.md
  - Evaluation: evaluation.md
  - Learned matcher: learned-matcher.md
  - Released Onshape pairs: released-pairs.md
  - Parasolid XT: xt.md
  - Viewer and renders: viewer.md
  - Speed, service, clusters: speed.md
  - Benchmarks: benchmarks.md
  - Dependencies: dependencies.md
  - Environment variables: reference/environment.md
