# Robot Dynamics, executable. Two commands do everything on a fresh machine:
#   make book   set up .venv and build the HTML book into _build/html (中文版: _build/html/zh)
#   make test   set up .venv and run every test (library, notebooks, book build, browser)
# Also: make lab, make notebooks, make bench, make exercises, make book-instructor, make grade,
#       make translations (after editing an English page: see CONTRIBUTING.md, "Translations").

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
JB     := $(VENV)/bin/jupyter-book
STAMP  := $(VENV)/.installed
JOBS   ?= 2

.PHONY: book book-zh translations test test-lib test-notebooks test-book test-browser lab notebooks bench chromium clean

$(STAMP): requirements.txt pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info < (3, 11) and "Python 3.11 or newer is needed (set PYTHON=...)")'
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps -e .
	touch $(STAMP)

book: $(STAMP)
	$(JB) build --quiet .
	$(PY) tools/zh_edition.py build
	@echo "The book is in _build/html/index.html"

# The Chinese edition alone, into _build/html/zh (after translating: see CONTRIBUTING.md).
book-zh: $(STAMP)
	$(PY) tools/zh_edition.py build

# After editing an English page: extract its messages and merge them into its Chinese catalogue
# (new messages empty, changed ones marked fuzzy), then translate them; see CONTRIBUTING.md.
translations: $(STAMP)
	rm -rf _build/gettext
	$(PY) tools/zh_edition.py pot _build/gettext
	$(VENV)/bin/sphinx-intl update --pot-dir _build/gettext --locale-dir locale --language zh_CN --no-obsolete

test: test-lib test-notebooks test-book test-browser

test-lib: $(STAMP)
	$(PY) -m pytest -n $(JOBS) -q tests dynlib --ignore=tests/test_book_pages.py --ignore=tests/test_search.py

test-notebooks: $(STAMP)
	$(PY) -m pytest -n $(JOBS) --dist loadfile -q -p no:cacheprovider --nbval chapters exercises/src

test-book: $(STAMP)
	rm -rf _build/html _build/.doctrees _build/.doctrees-zh
	$(JB) build --quiet --warningiserror --keep-going .
	$(PY) tools/zh_edition.py build --strict

test-browser: $(STAMP) chromium
	$(PY) -m pytest -q tests/test_book_pages.py tests/test_search.py

# Debian's Chromium for the browser check; installed when missing and we may (root + apt).
chromium:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    (apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium fonts-noto-cjk) >/dev/null \
	      || echo "could not install chromium: the browser check will be skipped"; \
	  else echo "chromium is missing and cannot be installed here (needs root and apt): the browser check will be skipped"; fi; }

lab: $(STAMP)
	$(VENV)/bin/jupyter lab chapters

# Re-run every chapter notebook and store its outputs (after changing dynlib or a chapter).
notebooks: $(STAMP)
	$(PY) tools/run_notebooks.py chapters/*.ipynb

bench: $(STAMP)
	@for script in benchmarks/*.py; do echo "== $$script"; $(PY) $$script || exit 1; done

clean:
	rm -rf _build

# Exercises, the grader and the instructor book (make exercises, make book-instructor, make grade).
include exercises/exercises.mk
