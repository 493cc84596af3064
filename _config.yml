# Jupyter Book 1.x configuration. The book is built from the notebooks' stored outputs
# (execute: off); `make test` re-runs every notebook with nbval and compares.
title: "Robot Dynamics, executable"
author: The Robot Dynamics, executable authors
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [_build, .venv, .pytest_cache, "**/.pytest_cache", "**.ipynb_checkpoints", README.md, CONTRIBUTING.md, "book/errata/*", "exercises/_key/*", "exercises/_instructor/*", node_modules, dynlib, tests, benchmarks, tools]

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
    chinese_search: book/_ext
    instructor_links: book/_ext
    # {glue:text} numbers in translated sentences (the Chinese edition): book/_ext/glue_translated.py
    glue_translated: book/_ext
    figure_alt: book/_ext
  config:
    # MathJax 4, served from the book itself (copied from node_modules at build time, see
    # book/_ext/offline_book.py), so pages typeset with no network; relative to _static.
    mathjax_path: mathjax/tex-mml-chtml.js
    mathjax3_config:
      loader:
        # The font's files are copied beside MathJax; by default MathJax 4 fetches them from a CDN.
        paths: {fonts: "[mathjax]/fonts"}
      output:
        # A display equation wider than the text column breaks at its top-level + and = signs;
        # what cannot break (a wide matrix) scrolls in its own box (book/_static/math.css).
        displayOverflow: linebreak
        # A little short of the column: a continued line is indented.
        linebreaks: {inline: true, width: "94%"}
      options:
        # As the book had with MathJax 3: hidden MathML for screen readers, and no speech
        # engine (MathJax 4 would start a 5 MB worker that re-parses every formula).
        enableEnrichment: false
        enableSpeech: false
        enableBraille: false
        enableExplorer: false
        enableComplexity: false
        # MathJax 4's menu (loaded with it) overrides the five options above from its own
        # settings, whose defaults turn enrichment, speech and Braille on: off here too, or
        # the speech worker runs anyway (20 to 40 s of typesetting on a long page on 2 cores
        # instead of about 1).
        menuOptions:
          settings: {assistiveMml: true, enrich: false, speech: false, braille: false, collapsible: false}
    # The scroll box and edge cue of a display equation that cannot break, on every page, and
    # the script that puts such a box in the Tab order (so the keyboard can scroll it); the
    # colours the theme gives too little contrast (WCAG 2.2 AA, tools/browser_check.py).
    html_static_path: [book/_static]
    html_css_files: [math.css, contrast.css, print.css]
    html_js_files: [math-scroll.js]
    # A cell's Markdown output (a table of numbers from the same run) is read as MyST, so its
    # $...$ math is typeset like the prose's.
    nb_render_markdown_format: myst
    # The HTML book is static: show a widget's still picture, not a dead widget view.
    nb_mime_priority_overrides:
      - ["html", "application/vnd.jupyter.widget-view+json", null]
      - ["html", "application/vnd.jupyter.widget-state+json", null]
    html_show_copyright: true
    # Chinese search: jieba cuts Chinese text into words (book/_ext/chinese_search.py adds the
    # book's terms, single characters and synonyms); English words are stemmed as before.
    html_search_language: zh
    html_context:
      default_mode: light
    suppress_warnings: ["myst.domains"]
    # The Chinese edition (tools/zh_edition.py, CONTRIBUTING.md "Translations"): one message
    # catalogue per page, locale/zh_CN/LC_MESSAGES/<page>.po, so translators can work on
    # different pages at once; no source line numbers in them, which would change on every edit.
    locale_dirs: [locale]
    gettext_compact: false
    gettext_location: false
