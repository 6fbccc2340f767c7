# Jupyter Book 1.x configuration (jupyter-book==1.0.4.post1; version 2 cannot build offline).
title: "coop: H2 cooperative control, reproduced"
author: "The coop developers, after F. Alvarez (2019)"
copyright: "2026"
logo: ""
only_build_toc_files: true

execute:
  # The notebooks are executed by papermill (book/execute.py) before the build;
  # the build only renders their executed copies.
  execute_notebooks: "off"

bibtex_bibfiles:
  - references.bib

html:
  use_repository_button: false
  use_issues_button: false
  home_page_in_navbar: true

sphinx:
  extra_extensions:
    - sphinx-mathjax-offline
    - sphinx_exercise
  local_extensions:
    dedupe_assets: _ext
  config:
    html_context:
      default_mode: auto        # an empty mode is a console error in pydata-sphinx-theme
    bibtex_reference_style: author_year
    html_show_copyright: true
    nb_output_stderr: remove-warn
    suppress_warnings: ["mystnb.unknown_mime_type"]
