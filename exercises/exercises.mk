# Exercises and the grader. Included by the top-level Makefile after PY, JB, STAMP, JOBS.
#
#   make exercises          sources -> student notebooks (committed) + grading keys (exercises/_key, not committed)
#   make exercises-run      re-run the exercise sources, store their outputs, then make exercises
#   make book-instructor    the book with solutions, in _build/instructor/_build/html
#   make grade KEY=... SUBMISSIONS=... OUT=...   grade a folder of submitted notebooks
#   make autograder KEY=... [ZIP=autograder.zip]  the Gradescope autograder of one exercise

EXERCISE_SRC := $(wildcard exercises/src/ex_*.ipynb)

.PHONY: exercises exercises-students exercises-run book-instructor grade autograder

exercises: $(STAMP) bwrap
	$(PY) -m dynlib.grading.cli build

# Student notebooks only: no kernel is started (what the student book needs).
exercises-students: $(STAMP)
	$(PY) -m dynlib.grading.cli build --no-key

exercises-run: $(STAMP) bwrap
	$(PY) tools/run_notebooks.py $(EXERCISE_SRC)
	$(PY) -m dynlib.grading.cli build

# Built with warnings as errors, like the student book (make test runs it).
book-instructor: $(STAMP) $(NODE_STAMP)
	$(PY) tools/instructor_book.py --toc _toc.yml --config _config.yml --out exercises/_instructor
	rm -rf _build/instructor
	$(JB) build --quiet --warningiserror --keep-going --toc exercises/_instructor/_toc.yml \
	  --config exercises/_instructor/_config.yml --path-output _build/instructor .
	@echo "The instructor book is in _build/instructor/_build/html/index.html"

grade: $(STAMP) bwrap
	@test -n "$(KEY)" -a -n "$(SUBMISSIONS)" -a -n "$(OUT)" || \
	  { echo "usage: make grade KEY=exercises/_key/ID.key.json SUBMISSIONS=folder OUT=results/ID"; exit 1; }
	$(PY) -m dynlib.grading.cli grade $(KEY) $(SUBMISSIONS) --out $(OUT) --jobs $(JOBS)

autograder: $(STAMP)
	@test -n "$(KEY)" || { echo "usage: make autograder KEY=exercises/_key/ID.key.json [ZIP=autograder.zip]"; exit 1; }
	$(PY) -m dynlib.grading.cli gradescope $(KEY) --out $(or $(ZIP),autograder.zip)
