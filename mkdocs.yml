site_name: hpn-kitchen
site_description: Hierarchical Planning in the Now (Kaelbling & Lozano-Pérez, ICRA 2011), in a simulated kitchen
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  *.py
theme:
  name: mkdocs
nav:
  - Home: index.md
  - Concepts: guide/concepts.md
  - Write your own domain: guide/own_domain.md
  - Contracts: guide/contracts.md
  - Worlds: guide/worlds.md
  - Problem files: guide/problem_files.md
  - The 2-D kitchen: guide/kitchen_2d.md
  - Benchmarks and sweeps: guide/benchmarks.md
  - API reference:
      - Fluents and goals: api/fluents.md
      - Operators and domains: api/operators.md
      - Planner and executive: api/planner.md
      - Worlds: api/worlds.md
      - Shared placement fluents: api/placement.md
      - Kitchens and the run sequence: api/kitchens.md
      - Kitchen (1-D): api/kitchen.md
      - Kitchen (2-D): api/kitchen_2d.md
      - Sweeps: api/sweeps.md
      - Classical peer: api/peer.md
      - Errors: api/errors.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_signature_annotations: false
            members_order: source
            merge_init_into_class: true
            filters: ["!^_"]
            extensions:
              - docs/griffe_runtime_dataclasses.py:RuntimeDataclasses
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
