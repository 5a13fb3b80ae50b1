# saferoute: the two commands are `make` (build and run the pipeline on the shipped sample
# data and on a freshly simulated study, results under out/) and `make test`.
.SHELLFLAGS := -eu -o pipefail -c
SHELL := /bin/bash
.DELETE_ON_ERROR:
.DEFAULT_GOAL := all

BUILD ?= build
JOBS ?= 2
BIN := $(BUILD)/bin
OUT ?= out
SUBJECTS ?= 56
SEED ?= 1
SAMPLE_STUDY := sample_data/study

.PHONY: all deps configure build test bench sample-data simulate clean

deps:
	@scripts/install-deps

$(BUILD)/CMakeCache.txt: CMakeLists.txt | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

configure: $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j$(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure --no-tests=error -j$(JOBS)

bench: build
	scripts/bench $(BUILD) bench/results.md

# The main job: features of every participant of the shipped sample study, and of a
# simulated full study (truth driver as the phasic signal until eda-preprocess exists).
all: build
	scripts/extract-study $(BIN) $(SAMPLE_STUDY) $(OUT)/sample
	$(BIN)/vr-simulate --subjects $(SUBJECTS) --seed $(SEED) --force -o $(OUT)/study
	scripts/extract-study $(BIN) $(OUT)/study $(OUT)/study-features
	@echo "make: results in $(OUT)/ (sample/samples.csv, study-features/samples.csv)"

simulate: build
	$(BIN)/vr-simulate --subjects $(SUBJECTS) --seed $(SEED) --force -o $(OUT)/study

# Regenerates the small study shipped in sample_data/ (deterministic for its seed).
sample-data: build
	$(BIN)/vr-simulate --subjects 3 --seed 2024 --force -o $(SAMPLE_STUDY)

clean:
	rm -rf $(BUILD) $(OUT)
