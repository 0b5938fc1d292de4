site_name: genie-inr
site_description: Fit neural signed distance fields to 3D shapes and edit them in closed form, without retraining.
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.tabs
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - content.code.copy
    - search.suggest
  palette:
    - scheme: default
      primary: indigo

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

# The generated study reports next to the pages' figures are data, linked from the pages, not pages of the site.
not_in_nav: |
  /baselines/*.md
  /constrained-edits/study/*.md
  /design-space/*.md
  /lifted-edits/*.md

exclude_docs: |
  /hooks/

hooks:
  - docs/hooks/cli_reference.py
  - docs/hooks/api_reference.py

plugins:
  - search
  - mkdocs-jupyter:
      include: ["tutorials/*.ipynb"]
      execute: true
      allow_errors: false
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_root_heading: true
            show_root_full_path: false
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            heading_level: 2
            merge_init_into_class: true
            show_if_no_docstring: true

nav:
  - Home: index.md
  - Getting started:
      - Install: getting-started/install.md
      - The demo: getting-started/demo.md
      - Your first fit and edit: getting-started/first-fit-and-edit.md
      - The editor: viewer.md
  - Tutorials:
      - Edit your own PyTorch SIREN: tutorials/edit-your-own-siren.ipynb
      - From a scan to a design space: tutorials/scan-to-design-space.ipynb
  - Concepts:
      - Features and the Gram: concepts/features-and-gram.md
      - Deformation modes: concepts/modes.md
      - "Editability η": concepts/eta.md
      - Span enrichment: enrichment.md
      - Constrained edits: constrained-edits.md
      - Lifted edits: lifted-edits.md
      - Architectures: architectures.md
      - Conventions: conventions.md
  - How-to guides:
      - Fit a mesh: how-to/fit-a-mesh.md
      - Edit toward a target mesh: how-to/edit-toward-a-mesh.md
      - Edit toward a point cloud: how-to/edit-toward-a-point-cloud.md
      - Drag or brush a surface: how-to/drag-and-brush.md
      - Keep the volume: how-to/keep-the-volume.md
      - Author a deformation: how-to/author-a-deformation.md
      - Import the authors' models: how-to/import-authors-models.md
      - Wrap your own PyTorch model: how-to/wrap-your-own-model.md
      - The design space: design-space.md
      - Run on a GPU: how-to/run-on-a-gpu.md
      - Run under torchrun: distributed.md
  - Reference:
      - Command line: reference/cli.md
      - Python API:
          - reference/api/index.md
          - Shapes and sampling: reference/api/shapes-and-sampling.md
          - Models and training: reference/api/models-and-training.md
          - Checkpoints: reference/api/checkpoints.md
          - Features, Gram and modes: reference/api/gram-and-modes.md
          - Edits: reference/api/edits.md
          - Meshes, metrics and pictures: reference/api/meshes-metrics-pictures.md
          - Design space: reference/api/design-space.md
      - Reliability: reliability.md
      - How it is put together: architecture.md
  - Benchmarks: benchmarks.md
  - Reproducing the paper:
      - paper.md
      - Modes and Gram stability: studies.md
      - External edits: external-edits.md
      - Baselines (Table 4): baselines.md
