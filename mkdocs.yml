site_name: smaclite-dsr
site_description: Dynamic Sight Range selection (DSR) for multi-agent RL on a fast SMAC substitute, LBF and RWARE
docs_dir: docs
site_dir: site
strict: true
nav:
  - Home: index.md
  - Environments and scenario files: environments.md
  - Training and trainers: training.md
  - Sight controllers: sight.md
  - Experiments and reports: experiments.md
  - Results: results.md
  - Speed: speed.md
  - Reliability: reliability.md
  - Architecture: architecture.md
# The studies' folders (docs/results/<study>/) are built as pages outside the nav: the results page
# links each report, and their own links (figures, CSV files, records) are checked like the others.
not_in_nav: |
  results/
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
