# make derive: set up the virtual environment if missing, then regenerate everything under generated/.
# make test:   likewise, then run every test (including the freshness check of generated/).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
BUILD  := build

.PHONY: derive test check-generated pdf example clean bench

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev]'
	touch $@

derive: $(STAMP)
	$(BIN)/python -m derive

test: $(STAMP)
	$(BIN)/python -m pytest -q

# Regenerate in memory and fail with a unified diff if generated/ differs (file set included).
check-generated: $(STAMP)
	$(BIN)/python -m derive --check

pdf: $(BUILD)/scara.pdf

$(BUILD)/scara.pdf: generated/latex/scara.tex
	mkdir -p $(BUILD)
	cd $(BUILD) && pdflatex -interaction=nonstopmode -halt-on-error ../generated/latex/scara.tex > pdflatex.log \
		|| (tail -30 pdflatex.log; exit 1)
	@echo "wrote $@"

example: $(BUILD)/scara_example
	$(BUILD)/scara_example

$(BUILD)/scara_example: generated/c/example.c generated/c/scara.c generated/c/scara.h
	mkdir -p $(BUILD)
	cc -std=c99 -O2 -Igenerated/c -o $@ generated/c/example.c generated/c/scara.c -lm

clean:
	rm -rf $(VENV) $(BUILD) *.egg-info .pytest_cache

# Build the C/C++ benchmarks (generated C against Pinocchio's C++, same flags) and run every benchmark:
# C per call, numpy per sample, operation counts, derivation time; writes benchmarks/RESULTS.md.
bench: $(STAMP)
	$(BIN)/python benchmarks/run.py
