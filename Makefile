# make derive: set up the virtual environment if missing, then regenerate everything under generated/.
# make test:   likewise, then run every test (including the freshness check of generated/).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
BUILD  := build

.PHONY: derive test test-fast lint check-generated pdf example ur5 clean bench bench-trees

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev]'
	touch $@

derive: $(STAMP)
	$(BIN)/python -m derive

# On every core (pytest-xdist); tests that share an expensive module fixture (a wheel, the documents'
# PDFs, a benchmark binary) carry an xdist_group mark and run on one worker (--dist loadgroup), and
# derivations of one description are shared by all workers (tests/derivations.py).
XDIST := -n auto --dist loadgroup

test: $(STAMP)
	$(BIN)/python -m pytest -q $(XDIST)

# Everything but the slow tier (wheel install, fuzzing, freshness under several hash seeds, notebooks,
# PDF builds): the loop while developing.
test-fast: $(STAMP)
	$(BIN)/python -m pytest -q $(XDIST) -m "not slow"

# ruff (style, imports, likely bugs) and mypy (types) over the toolkit, its tests and benchmarks, and
# the layers contract of derive/ (each layer imports only from those below it; no cycle).
lint: $(STAMP)
	$(BIN)/python -m ruff check derive tests benchmarks
	$(BIN)/python -m mypy
	$(BIN)/python -m pytest -q -p no:cacheprovider tests/test_layers.py

# Regenerate in memory and fail with a unified diff if generated/ differs (file set included).
check-generated: $(STAMP)
	$(BIN)/python -m derive --check

pdf: $(BUILD)/scara.pdf

# pdflatex until the cross-references and table widths settle (no "Rerun" left in the log), at most
# four times; only what TeX Live's base packages provide, so no latexmk is needed. TEXINPUTS finds Fig. 2
# wherever BUILD is.
$(BUILD)/scara.pdf: generated/latex/scara.tex generated/figures/fig2_torques.png
	mkdir -p $(BUILD)
	cd $(BUILD) && for run in 1 2 3 4; do \
		TEXINPUTS=$(CURDIR)/generated/figures: pdflatex -interaction=nonstopmode -halt-on-error $(CURDIR)/generated/latex/scara.tex > pdflatex.log \
			|| { tail -30 pdflatex.log; exit 1; }; \
		grep -q Rerun scara.log || break; \
	done; \
	if grep Rerun scara.log; then echo "cross-references did not settle after 4 runs"; exit 1; fi
	@echo "wrote $@"

# The example program, built into build/ (not the repository root) and run.
example: $(BUILD)/scara_example
	$(BUILD)/scara_example

$(BUILD)/scara_example: generated/c/example.c generated/c/scara.c generated/c/scara.h
	mkdir -p $(BUILD)
	cc -std=c99 -O2 -Igenerated/c -o $@ generated/c/example.c generated/c/scara.c -lm

# The README's URDF example: the UR5 of example-robot-data (a dev extra) to C, Python and PDF in
# $(BUILD)/ur5/.
UR5_URDF = $(shell $(BIN)/python -c "from importlib.metadata import distribution as d; print(d('example-robot-data').locate_file('cmeel.prefix/share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf'))")

ur5: $(STAMP)
	$(BIN)/python -m derive "$(UR5_URDF)" --out $(BUILD)/ur5 --name ur5
	cd $(BUILD)/ur5/latex && for run in 1 2 3 4; do \
		pdflatex -interaction=nonstopmode -halt-on-error ur5.tex > pdflatex.log || { tail -30 pdflatex.log; exit 1; }; \
		grep -q Rerun ur5.log || break; \
	done
	@echo "wrote $(BUILD)/ur5/{c,python,latex}/ur5.* and $(BUILD)/ur5/latex/ur5.pdf"

clean:
	rm -rf $(VENV) $(BUILD) dist *.egg-info .pytest_cache

# Build the C/C++ benchmarks (generated C against Pinocchio's C++, same flags) and run every benchmark:
# C per call, numpy per sample, operation counts, derivation time; writes benchmarks/RESULTS.md. Then the
# inverse kinematics (closed form against EAIK; numeric against Pinocchio's damped least squares, from
# seeds near the truth and from random seeds with restarts) and the wall-clock budgets the tests do not
# assert (benchmarks/budgets.py; fails if one is over).
bench: $(STAMP)
	$(BIN)/python benchmarks/run.py
	$(BIN)/python benchmarks/ik_closed_form.py
	$(BIN)/python benchmarks/ik_numeric.py --rebuild
	$(BIN)/python benchmarks/ik_numeric.py --random
	$(BIN)/python benchmarks/budgets.py

# The trees' rows alone (benchmarks/trees.py): Solo12 and ANYmal C floating and Baxter derived from their URDFs,
# their generated inverse_dynamics, mass_matrix and forward_dynamics against Pinocchio's rnea, crba
# and aba in one process (-O3 -march=native), and Solo12's derive time; builds only what they need.
# Writes benchmarks/TREES.md.
bench-trees: $(STAMP)
	$(BIN)/python benchmarks/trees.py --write
