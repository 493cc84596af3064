# Robot Dynamics, executable. Two commands do everything on a fresh machine:
#   make book   set up .venv and build the HTML book into _build/html
#   make test   set up .venv and run every test (library, notebooks, both books' builds, browser)
# Also: make lab, make notebooks, make bench, make exercises, make book-instructor, make grade.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
JB     := $(VENV)/bin/jupyter-book
STAMP  := $(VENV)/.installed
JOBS   ?= 2

.PHONY: book test test-lib test-notebooks test-book test-browser lab notebooks bench chromium clean

$(STAMP): requirements.txt pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info < (3, 11) and "Python 3.11 or newer is needed (set PYTHON=...)")'
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps -e .
	touch $(STAMP)

# MathJax 4 and its font for the offline book (pinned with their hashes in package-lock.json).
NODE_STAMP := node_modules/.installed
$(NODE_STAMP): package.json package-lock.json
	npm ci --ignore-scripts --no-audit --no-fund --loglevel=error
	touch $(NODE_STAMP)

book: $(STAMP) $(NODE_STAMP)
	$(JB) build --quiet .
	@echo "The book is in _build/html/index.html"

test: test-lib test-notebooks test-book book-instructor test-browser

test-lib: $(STAMP)
	$(PY) -m pytest -n $(JOBS) -q tests dynlib --ignore=tests/test_book_pages.py

test-notebooks: $(STAMP)
	$(PY) -m pytest -n $(JOBS) --dist loadfile -q -p no:cacheprovider --nbval chapters exercises/src

test-book: $(STAMP) $(NODE_STAMP)
	rm -rf _build/html _build/.doctrees
	$(JB) build --quiet --warningiserror --keep-going .

test-browser: $(STAMP) chromium
	$(PY) -m pytest -q tests/test_book_pages.py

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
