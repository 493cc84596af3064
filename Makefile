# Robot Dynamics, executable. Two commands do everything on a fresh machine:
#   make book   set up .venv and build the HTML book into _build/html (中文版: _build/html/zh)
#   make test   set up .venv and run every test (library, notebooks, both editions' and the instructor
#               book's builds, browser, JupyterLab); its last lines say what it could not run here
# While working: make check (lint, dynlib's tests and doctests, the judge, the translations; ~2 min).
# Also: make lab, make notebooks, make bench, make exercises, make book-instructor, make grade,
#       make translations (after editing an English page: see CONTRIBUTING.md, "Translations").

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
JB     := $(VENV)/bin/jupyter-book
STAMP  := $(VENV)/.installed
JOBS   ?= 2

.PHONY: book book-zh translations test check lint test-lib test-notebooks test-book book-english-strict book-chinese-strict test-browser test-live lab notebooks bench chromium bwrap clean

# What a run could not run here (each skipped test with its reason, a tool that could not be
# installed): the tests' conftest appends to this file, and make test and make check print it last.
NOT_RUN := _build/not-run.txt
export DYNLIB_NOT_RUN := $(CURDIR)/$(NOT_RUN)
START_NOT_RUN = mkdir -p _build && : > $(NOT_RUN)
REPORT_NOT_RUN = if [ -s $(NOT_RUN) ]; then echo "== Not run here ($$(wc -l < $(NOT_RUN))), each with its reason:"; \
  cat $(NOT_RUN); else echo "== Everything ran: no test was skipped."; fi

# The development set (requirements.txt pins every distribution; the groups are pyproject.toml's
# extras, pinned by tools/requirements_lock.py: see CONTRIBUTING.md, "Dependencies").
# uv (pinned in requirements.txt, installed first by pip) installs the same pins as pip would, with
# parallel downloads: 52 s against pip's 116 s on this machine with empty caches. --compile-bytecode:
# the many processes of the tests (kernels, workers) then read bytecode instead of compiling it each.
UV := $(VENV)/bin/uv
$(STAMP): requirements.txt pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info < (3, 11) and "Python 3.11 or newer is needed (set PYTHON=...)")'
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check $$(grep -o '^uv==[^ ]*' requirements.txt)
	$(UV) pip install --quiet --python $(PY) --compile-bytecode -r requirements.txt
	$(UV) pip install --quiet --python $(PY) --no-deps -e .
	touch $(STAMP)

# MathJax 4 and its font for the offline book (pinned with their hashes in package-lock.json).
NODE_STAMP := node_modules/.installed
$(NODE_STAMP): package.json package-lock.json
	npm ci --ignore-scripts --no-audit --no-fund --loglevel=error
	touch $(NODE_STAMP)

book: $(STAMP) $(NODE_STAMP)
	$(JB) build --quiet .
	$(PY) tools/zh_edition.py build
	@if command -v chromium >/dev/null 2>&1; then $(MAKE) --no-print-directory pdf; \
	  else echo "Chromium is missing: no PDF of the book (make chromium, then make pdf)"; fi
	@echo "The book is in _build/html/index.html"

# The Chinese edition alone, into _build/html/zh (after translating: see CONTRIBUTING.md).
book-zh: $(STAMP) $(NODE_STAMP)
	$(PY) tools/zh_edition.py build

# After editing an English page: extract its messages and merge them into its Chinese catalogue
# (new messages empty, changed ones marked fuzzy), then translate them; see CONTRIBUTING.md.
translations: $(STAMP) $(NODE_STAMP)
	rm -rf _build/gettext
	$(PY) tools/zh_edition.py pot _build/gettext
	$(VENV)/bin/sphinx-intl update --pot-dir _build/gettext --locale-dir locale --language zh_CN --no-obsolete

# make test: every part below as one graph, run by make -j (TEST_AT_ONCE parts at a time, each
# shown whole when it ends, -Otarget). A part starts when what it reads is there (IN_TEST, below):
# the three books build while dynlib's tests run, the PDFs print while the browser checks the pages,
# and JupyterLab and the students' venv (pip) start beside them. The parts wait on kernels, timeouts,
# pip's downloads and page loads for much of their time, and together they keep both cores busy
# (measured: CONTRIBUTING.md, "Tests").
TEST_AT_ONCE ?= 4
TEST_PARTS := test-book test-lib test-lab lint test-notebooks test-browser test-pdf test-run-elsewhere
test:
	@$(START_NOT_RUN)
	@$(MAKE) --no-print-directory -j$(TEST_AT_ONCE) -Otarget IN_TEST=1 $(TEST_PARTS)
	@$(REPORT_NOT_RUN)

ifdef IN_TEST
# Inside make test: apt installs one tool at a time (it holds a lock); the parts that read the
# built books wait for them.
poppler: chromium
bwrap: poppler
test-browser pdf test-run-elsewhere: books
endif

# The quick loop: the test files that start no kernel, browser or book build, chosen by their
# measured time (CONTRIBUTING.md, "Tests"), and every doctest of dynlib (the wheel builder's, in tools/, builds
# a wheel: it runs in test-lib).
CHECK_TESTS := $(addprefix tests/,$(addsuffix .py,test_bad_input test_chain test_draw test_errata_links \
  test_grading_build test_grading_equivalence test_grading_piecewise test_grading_soundness test_inertia test_lagrange \
  test_lagrange_mechanics test_models test_plots test_requirements test_rnea test_simulate \
  test_student_requirements test_translations))
check: $(STAMP) $(NODE_STAMP)
	@$(START_NOT_RUN)
	@$(MAKE) --no-print-directory lint
	$(PY) -m pytest -n $(JOBS) -q -p no:cacheprovider $(CHECK_TESTS) dynlib
	@$(REPORT_NOT_RUN)

# ruff: lint and format check, configured in pyproject.toml.
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

# Tests that need the built book (test-book builds it) are left to the later targets.
AFTER_BOOK := tests/test_book_pages.py tests/test_search.py tests/test_zh_pages.py tests/test_glued_prose.py tests/test_figure_alt.py tests/test_lab.py tests/test_run_elsewhere.py tests/test_pdf.py

test-lib: $(STAMP) $(NODE_STAMP) bwrap
	$(PY) -m pytest -n $(JOBS) -q tests dynlib tools/dynlib_wheel.py $(addprefix --ignore=,$(AFTER_BOOK))

# The exercise sources (with their solutions; not offered). The chapters' nbval run is in test-live:
# tests/test_run_elsewhere.py compares their outputs in a student's environment, made from the book.
test-notebooks: $(STAMP)
	$(PY) -m pytest -n $(JOBS) --dist loadfile -q -p no:cacheprovider --nbval exercises/src

# The three editions with warnings as errors, from scratch, two builds at a time (a Sphinx build
# uses one core; each keeps its own output and doctrees); inside make test all three at once, since
# half of make test waits for them.
test-book: books
	$(PY) -m pytest -q -p no:xdist tests/test_figure_alt.py

.PHONY: books
books: $(STAMP) $(NODE_STAMP)
	rm -rf _build/html _build/.doctrees _build/.doctrees-zh
	$(MAKE) --no-print-directory $(if $(IN_TEST),-j3,-j2) book-english-strict book-chinese-strict book-instructor

book-english-strict: $(STAMP) $(NODE_STAMP)
	$(JB) build --quiet --warningiserror --keep-going .

book-chinese-strict: $(STAMP) $(NODE_STAMP)
	$(PY) tools/zh_edition.py build --strict

test-browser: $(STAMP) $(NODE_STAMP) chromium
	$(PY) -m pytest -q tests/test_book_pages.py tests/test_search.py tests/test_zh_pages.py tests/test_glued_prose.py

# The PDFs (make pdf) and what tests/test_pdf.py reads in them.
.PHONY: test-pdf
test-pdf: pdf poppler
	$(PY) -m pytest -q tests/test_pdf.py

# The notebooks live: in JupyterLab (headless Chromium), and under nbval in a new virtual
# environment made only from the book's wheel and requirements (the chapters' one nbval run).
# One file a worker: the lab's waits on its browser overlap the other file's pip install and
# notebook runs.
test-live: $(STAMP) chromium
	$(PY) -m pytest -n $(JOBS) --dist loadfile -q tests/test_lab.py tests/test_run_elsewhere.py

# make test runs the two files of test-live as parts of their own: JupyterLab reads no built book,
# so it starts at once; the students' venv waits for the book's run/ files.
.PHONY: test-lab test-run-elsewhere
test-lab: $(STAMP) chromium
	$(PY) -m pytest -q -p no:xdist tests/test_lab.py

test-run-elsewhere: $(STAMP)
	$(PY) -m pytest -q -p no:xdist tests/test_run_elsewhere.py

# Debian's Chromium for the browser check; installed when missing and we may (root + apt).
chromium:
	@command -v chromium >/dev/null 2>&1 || { mkdir -p _build; \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    (apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium fonts-noto-cjk) >/dev/null \
	      || echo "chromium: could not be installed (apt): the browser check will be skipped" | tee -a $(NOT_RUN); \
	  else echo "chromium: missing and cannot be installed here (needs root and apt): the browser check will be skipped" \
	    | tee -a $(NOT_RUN); fi; }

# The book on paper: each edition printed by Chromium from the built HTML, joined into one PDF
# with bookmarks (tools/book_pdf.py), in _build/html/pdf/ and _build/html/zh/pdf/ where the front
# page links them. Builds the book first when it is not built.
.PHONY: pdf poppler
# The instructor edition has the same front page, with the same links: the PDFs go there too.
INSTRUCTOR_HTML := _build/instructor/_build/html
pdf: $(STAMP) $(NODE_STAMP) chromium
	@test -f _build/html/book/preface.html -a -f _build/html/zh/book/preface.html \
	  || $(MAKE) --no-print-directory book-english-strict book-chinese-strict
	$(PY) tools/book_pdf.py _build/html \
	  $(if $(wildcard $(INSTRUCTOR_HTML)/book/preface.html),--link-into $(INSTRUCTOR_HTML)/pdf)

# Debian's poppler-utils: tests/test_pdf.py reads the PDFs' text and renders sheets to pictures.
poppler:
	@command -v pdftoppm >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    (apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q poppler-utils) >/dev/null \
	      || echo "could not install poppler-utils: the PDF test will be skipped"; \
	  else echo "poppler-utils is missing and cannot be installed here (needs root and apt): the PDF test will be skipped"; fi; }

# Debian's bubblewrap: the grader's sandbox (namespaces, private tmpfs, PID namespace); installed
# when missing and we may (root + apt). Without it the grader falls back (exercises/GRADING.md).
# libseccomp2: the library the system call filter is built with (pyseccomp loads it).
bwrap:
	@{ command -v bwrap && ldconfig -p | grep -q libseccomp.so.2; } >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    (apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q bubblewrap libseccomp2) >/dev/null \
	      || echo "could not install bubblewrap and libseccomp2: the grader will run kernels without namespaces or filter"; \
	  else echo "bubblewrap or libseccomp2 is missing and cannot be installed here (needs root and apt): the grader will run kernels without namespaces or filter"; fi; }

# JupyterLab on the whole repository, opened at chapters/: the exercises are reachable too, so
# the chapters' links to ../exercises/ work. Jupyter refuses root unless told (CI, containers).
lab: $(STAMP)
	$(VENV)/bin/jupyter lab --ServerApp.root_dir="$(CURDIR)" --LabApp.default_url=/lab/tree/chapters \
	  $$([ "$$(id -u)" = 0 ] && echo --allow-root)

# Re-run every chapter notebook and store its outputs (after changing dynlib or a chapter).
notebooks: $(STAMP)
	$(PY) tools/run_notebooks.py chapters/*.ipynb

bench: $(STAMP)
	@for script in benchmarks/*.py; do echo "== $$script"; $(PY) $$script || exit 1; done

clean:
	rm -rf _build

# Exercises, the grader and the instructor book (make exercises, make book-instructor, make grade).
include exercises/exercises.mk
