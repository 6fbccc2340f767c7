# Jupyter Book 1.x configuration (jupyter-book==1.0.4.post1; version 2 cannot build offline).
title: "Sharing one channel: H2 cooperative control, reproduced and extended"
author: "The coop developers, after A. M. Flores Alvarez (2019)"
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
    - sphinx_proof
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
  local_extensions:
    dedupe_assets: _ext
  config:
    html_context:
      default_mode: auto        # an empty mode is a console error in pydata-sphinx-theme
    bibtex_reference_style: author_year
    html_show_copyright: true
    nb_output_stderr: remove-warn
    suppress_warnings: ["mystnb.unknown_mime_type"]
    # Library reference (book/reference.md): numpydoc docstrings, no type hints in signatures.
    # Types named in docstrings (ndarray, Network, array_like ...) are not all documented
    # objects, so class/data references from docstrings are not checked by -n; function and
    # module references still are.
    autodoc_typehints: none
    autodoc_member_order: bysource
    napoleon_numpy_docstring: true
    napoleon_google_docstring: false
    nitpick_ignore_regex: [["py:class", ".*"], ["py:data", ".*"], ["py:obj", ".*"], ["py:attr", ".*"], ["py:exc", ".*"]]
    # The student edition (make book EDITION=student) sets hide_solutions: true.
    hide_solutions: false
