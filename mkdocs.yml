# The documentation site: `pip install '.[docs]' && mkdocs build --strict` (site/ is the output).
site_name: kirchtaylor
site_description: Static shapes of nonhomogeneous Kirchhoff rods with heyoka's Taylor integrator
docs_dir: docs
site_dir: site
exclude_docs: |
  *.py
strict: true
# the reports copied in by docs/hooks.py are reached from results.md, not from the menu
not_in_nav: |
  results/validation/*
  results/benchmarks/*
use_directory_urls: false
# every kind of broken link a warning (so an error under strict), anchors included
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
  palette:
    primary: indigo

nav:
  - Home: index.md
  - User guide: guide.md
  - Units and conventions: units.md
  - Tutorials:
      - tutorials/index.md
      - The Appendix at any precision: tutorials/appendix.md
      - A strobe map and its island centres: tutorials/strobe.md
      - Continuation in omega: tutorials/continuation.md
      - A chaos map, stored and resumed: tutorials/chaos.md
      - A rod in 3D and its files: tutorials/rod.md
      - My tandem repeat: tutorials/sequence.md
      - Finite rods held at their ends: tutorials/finite.md
  - API reference:
      - api/index.md
      - Parameters, profiles, the rod: api/model.md
      - Orbits and strobe maps: api/maps.md
      - Periodic orbits and continuation: api/periodic.md
      - Certified periodic orbits: api/certify.md
      - Finite rods: api/finite.md
      - Chaos indicators: api/chaos.md
      - Runs on HDF5: api/store.md
      - Sweeps: api/sweep.md
      - Results, options, errors: api/results.md
      - The paper's Appendix: api/appendix.md
      - kirchtaylor.homogeneous: api/homogeneous.md
  - Validation and benchmarks: results.md

hooks:
  - docs/hooks.py

extra_css:
  - stylesheets/extra.css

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

plugins:
  - search
  - markdown-exec
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          inventories: []
          options:
            docstring_style: numpy
            docstring_section_style: table
            show_root_heading: true
            show_root_full_path: true
            show_root_members_full_path: false
            show_object_full_path: false
            show_source: false
            show_bases: false
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            members_order: source
            merge_init_into_class: true
            show_if_no_docstring: false
            filters: ["!^_"]
            heading_level: 2
