# The paper's figures and a report from an experiment folder: `make figures` and
# `make reproduce` in the top Makefile call this file (it builds nothing itself, so that a
# test can run it on the built tools). Every participant is a target of its own, so
# `make -j` runs them in parallel and an unchanged participant is not redone.
#   make -f scripts/reproduce.mk BIN=build/bin STUDY=study OUT=out figures|report
.SHELLFLAGS := -eu -o pipefail -c
SHELL := /bin/bash
.DELETE_ON_ERROR:
.SECONDARY:
.DEFAULT_GOAL := reproduce

BIN ?= build/bin
OUT ?= out
STUDY ?= $(OUT)/study
WORK := $(OUT)/work
FIGURES := $(OUT)/figures
K_RANGE ?= 1 2 3 4 5
EDA_METHOD ?= cda
K_PLAN ?= $(if $(filter 2,$(K_RANGE)),2,$(lastword $(K_RANGE)))
SEED ?= 1
B_A ?= 3 2.5 2 1.5 1
PROBLEM ?= sample_data/problems/intersection.json
PY := /usr/bin/python3
HERE := $(dir $(lastword $(MAKEFILE_LIST)))
TIMED = $(HERE)timed $(WORK)/times

ifeq ($(wildcard $(STUDY)/study.json),)
$(error $(STUDY)/study.json not found: STUDY must be an experiment folder (sample_data/README.md))
endif
ifeq ($(filter $(K_PLAN),$(K_RANGE)),)
$(error K_PLAN ($(K_PLAN)) must be one of K_RANGE ($(K_RANGE)): the HMM that plans is evaluated with the others)
endif
IDS := $(shell $(PY) -c 'import json,sys; print(" ".join(p["id"] for p in json.load(open(sys.argv[1]))["participants"]))' $(STUDY)/study.json)
SHOWN := $(firstword $(IDS))
# The test set: a third of the participants (at least 1; the paper's 18 of 56) unless given.
ifeq ($(TEST_SUBJECTS),)
TEST_SUBJECTS := $(shell n=$(words $(IDS)); t=$$((n / 3)); echo $$((t > 0 ? t : 1)))
$(info reproduce: test subjects: $(TEST_SUBJECTS) of the $(words $(IDS)) participants (a third; TEST_SUBJECTS=N to choose))
endif
# Figures that compare with the simulator's truth only when the study has truth.csv files;
# the oracle, and every path scored under the truth, when it has truth-model.json.
HAS_TRUTH := $(if $(wildcard $(STUDY)/$(SHOWN)/truth.csv),yes,)
TRUTH_MODEL := $(wildcard $(STUDY)/truth-model.json)

.PHONY: reproduce figures report
reproduce: figures report
report: $(OUT)/report.md

# Per participant: skin conductance -> phasic driver -> samples.
$(WORK)/eda/%.csv: $(STUDY)/%/eda.csv $(BIN)/eda-preprocess
	@mkdir -p $(@D)
	$(TIMED) eda-preprocess-$* $(BIN)/eda-preprocess --quiet --method $(EDA_METHOD) $< -o $@ --report $(@:.csv=.json) \
	  --events $(STUDY)/$*/events.csv --measures $(@:.csv=-events.csv)
$(WORK)/features/%.csv: $(WORK)/eda/%.csv $(STUDY)/%/robot.csv $(STUDY)/%/events.csv $(STUDY)/study.json $(BIN)/feature-extract
	@mkdir -p $(@D)
	$(TIMED) feature-extract-$* $(BIN)/feature-extract --quiet $(STUDY)/$* --phasic $< -o $@
# The whole session of the participant shown, the robot parked while absent (figure 1).
$(WORK)/session/%.csv: $(WORK)/eda/%.csv $(STUDY)/%/robot.csv $(BIN)/feature-extract
	@mkdir -p $(@D)
	$(BIN)/feature-extract --quiet $(STUDY)/$* --phasic $< --absent park -o $@

$(WORK)/samples.csv: $(IDS:%=$(WORK)/features/%.csv)
	$(PY) $(HERE)concat-csv $^ > $@.tmp && mv $@.tmp $@

# The paper's protocol: a seeded subject split, the least-squares baseline and the HMM for
# each K on the training subjects, all evaluated on the test subjects.
$(WORK)/model/train.txt $(WORK)/model/test.txt &: $(WORK)/samples.csv $(BIN)/subject-split
	@mkdir -p $(@D)
	$(BIN)/subject-split $< --test-count $(TEST_SUBJECTS) --seed $(SEED) --quiet \
	  --train $(WORK)/model/train.txt --test $(WORK)/model/test.txt
$(WORK)/model/gauss.json: $(WORK)/samples.csv $(WORK)/model/train.txt $(BIN)/hmm-fit
	$(TIMED) hmm-fit-gauss $(BIN)/hmm-fit $< --subjects $(WORK)/model/train.txt --kind gaussian --quiet -o $@
$(WORK)/model/hmm%.json: $(WORK)/samples.csv $(WORK)/model/train.txt $(BIN)/hmm-fit
	$(TIMED) hmm-fit-K$* $(BIN)/hmm-fit $< --subjects $(WORK)/model/train.txt -K $* --seed $(SEED) --quiet -o $@
MODELS := $(WORK)/model/gauss.json $(K_RANGE:%=$(WORK)/model/hmm%.json)
# With the simulator's truth too: how much of y a model that knows the true response explains.
EVALUATED := $(MODELS) $(if $(TRUTH_MODEL),$(WORK)/model/truth.json)
$(WORK)/model/table.csv $(WORK)/model/predictions.csv &: $(EVALUATED) $(WORK)/samples.csv $(WORK)/model/test.txt $(BIN)/arousal-eval
	$(TIMED) arousal-eval $(BIN)/arousal-eval $(EVALUATED:%=--model %) $(WORK)/samples.csv \
	  --subjects $(WORK)/model/test.txt --predictions $(WORK)/model/predictions.csv --quiet -o $(WORK)/model/table.csv

# Flight paths for each b_a with the HMM (K_PLAN) and with least squares, each b_a
# continuing from the previous one's path.
$(WORK)/plan/%.done: $(WORK)/model/%.json $(PROBLEM) $(BIN)/path-plan
	@mkdir -p $(@D)
	previous=(); for b in $(B_A); do \
	  $(TIMED) path-plan-$*-$$b $(BIN)/path-plan --problem $(PROBLEM) --model $< --threshold $$b "$${previous[@]}" \
	    --quiet -o $(@D)/$*-$$b.json --samples 400 --samples-out $(@D)/$*-$$b.csv; \
	  previous=(--initial $(@D)/$*-$$b.json); \
	done; touch $@
# The hulls are drawn for the lowest b_a's path (the most curved one).
$(WORK)/plan/hulls.csv: $(WORK)/plan/hmm$(K_PLAN).done
	b=$(lastword $(B_A)); $(BIN)/path-plan --problem $(PROBLEM) --model $(WORK)/model/hmm$(K_PLAN).json \
	  --threshold $$b --initial $(WORK)/plan/hmm$(K_PLAN)-$$b.json --quiet -o $(WORK)/plan/hulls-path.json \
	  --samples 400 --samples-out $(WORK)/plan/hulls-path.csv --hulls 2 --hulls-out $@
PLANNERS := hmm$(K_PLAN) gauss $(if $(TRUTH_MODEL),truth)
PLANS := $(PLANNERS:%=$(WORK)/plan/%.done)

# The oracle plans the same sweep with the simulator's true response; then every path is
# scored under the truth at its own b_a.
$(WORK)/model/truth.json: $(TRUTH_MODEL)
	@mkdir -p $(@D)
	cp $< $@
$(WORK)/plan/scores.csv: $(PLANS) $(TRUTH_MODEL) $(BIN)/path-eval
	for b in $(B_A); do \
	  $(BIN)/path-eval $(PLANNERS:%=$(WORK)/plan/%-$$b.json) --model $(TRUTH_MODEL) --problem $(PROBLEM) \
	    --threshold $$b --quiet -o $(@D)/scores-$$b.csv; \
	done
	$(PY) $(HERE)concat-csv $(B_A:%=$(@D)/scores-%.csv) > $@.tmp && mv $@.tmp $@
SCORES := $(if $(TRUTH_MODEL),$(WORK)/plan/scores.csv)

# Figures: the data each plot needs, then gnuplot (PNG for the README, PDF for papers).
FIGURE_NAMES := flights eda phasic likelihood prediction hulls paths em-trace extrapolation $(if $(HAS_TRUTH),attention) \
  $(if $(TRUTH_MODEL),front)
FIGURE_FILES := $(foreach f,$(FIGURE_NAMES),$(FIGURES)/$(f).png $(FIGURES)/$(f).pdf)
figures: $(FIGURE_FILES)

$(WORK)/plot/.done: $(HERE)figure-data $(WORK)/eda/$(SHOWN).csv $(WORK)/session/$(SHOWN).csv \
    $(WORK)/model/table.csv $(WORK)/model/predictions.csv $(PLANS) $(WORK)/plan/hulls.csv $(SCORES)
	@mkdir -p $(@D)
	$(PY) $(HERE)figure-data --study $(STUDY) --work $(WORK) --shown $(SHOWN) --k-plan $(K_PLAN) \
	  --b-a "$(B_A)" --problem $(PROBLEM) --planners "$(PLANNERS)" --out $(@D)
	touch $@
$(WORK)/plot/extrapolation.dat: $(HERE)extrapolation-data $(WORK)/model/hmm$(K_PLAN).json $(BIN)/arousal-eval
	@mkdir -p $(@D)
	$(PY) $(HERE)extrapolation-data --model $(WORK)/model/hmm$(K_PLAN).json --bin $(BIN) --out $(@D)
$(FIGURES)/extrapolation.png $(FIGURES)/extrapolation.pdf: $(WORK)/plot/extrapolation.dat
$(FIGURES)/%.png $(FIGURES)/%.pdf &: $(HERE)figures/%.gp $(HERE)figures/style.gp $(WORK)/plot/.done
	@mkdir -p $(@D)
	for format in png pdf; do \
	  gnuplot -e "data='$(WORK)/plot'; out='$(FIGURES)/$*'; format='$$format'; style='$(HERE)figures/style.gp'" $<; \
	done

$(OUT)/report.md: $(HERE)make-report $(HERE)truth_check.py $(WORK)/model/table.csv $(WORK)/model/predictions.csv $(PLANS) $(MODELS) $(SCORES)
	$(PY) $(HERE)make-report --study $(STUDY) --work $(WORK) --k-range "$(K_RANGE)" --k-plan $(K_PLAN) \
	  --b-a "$(B_A)" > $@.tmp && mv $@.tmp $@
