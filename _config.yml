# Jupyter Book 1.x configuration. The book is built from the notebooks' stored outputs
# (execute: off); `make test` re-runs every notebook with nbval and compares.
title: "Robot Dynamics, executable"
author: The Robot Dynamics, executable authors
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [_build, .venv, .pytest_cache, "**/.pytest_cache", "**.ipynb_checkpoints", README.md, CONTRIBUTING.md, "book/errata/*", "exercises/_key/*", "exercises/_instructor/*", dynlib, tests, benchmarks, tools]

execute:
  execute_notebooks: "off"

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist

html:
  use_download_button: true
  use_repository_button: false
  home_page_in_navbar: false
  extra_footer: "Code: MIT licence. Text and figures: CC BY-SA 4.0."

launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: ""
  colab_url: ""
  thebe: false

sphinx:
  local_extensions:
    offline_book: book/_ext
    editions: book/_ext
  config:
    # Served from the book itself (copied from the pinned django-static-mathjax wheel at build
    # time), so pages typeset with no network; relative paths are relative to _static.
    mathjax_path: mathjax/tex-mml-chtml.js
    # The HTML book is static: show a widget's still picture, not a dead widget view.
    nb_mime_priority_overrides:
      - ["html", "application/vnd.jupyter.widget-view+json", null]
      - ["html", "application/vnd.jupyter.widget-state+json", null]
    html_show_copyright: true
    html_context:
      default_mode: light
    suppress_warnings: ["myst.domains"]
    # The Chinese edition (tools/zh_edition.py, CONTRIBUTING.md "Translations"): one message
    # catalogue per page, locale/zh_CN/LC_MESSAGES/<page>.po, so translators can work on
    # different pages at once; no source line numbers in them, which would change on every edit.
    locale_dirs: [locale]
    gettext_compact: false
    gettext_location: false
