# SPDX-License-Identifier: BSD-3-Clause
# One-command entry points (see README.md). Everything builds out of tree in build/.
SHELL := /bin/bash
# Debian's python3 (with catkin_pkg, rospy) must win over any pyenv shim.
export PATH := /usr/bin:$(PATH)
BUILD ?= build
JOBS ?= 2
SETUP := source $(BUILD)/devel/setup.bash

.PHONY: all deps build test test-asan fuzz bench demo report format clean

all: build

deps:
	@scripts/install_deps.sh

$(BUILD)/Makefile: CMakeLists.txt package.xml
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DCATKIN_ENABLE_TESTING=ON

build: deps $(BUILD)/Makefile
	cmake --build $(BUILD) -j$(JOBS)

test: build
	cmake --build $(BUILD) --target tests -j$(JOBS)
	$(SETUP) && ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

# The whole suite under AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/ (scripts/test_asan.sh; not part
# of `make test`: about 40 minutes on 2 cores). Any sanitizer report fails it.
test-asan: deps
	@scripts/test_asan.sh

# libFuzzer targets of test/fuzz, clang build in build-fuzz/, 10^6 inputs each (scripts/fuzz.sh; not part of make
# test). FUZZ_RUNS, FUZZ_TARGETS, FUZZ_MAX_S override.
fuzz: deps
	@scripts/fuzz.sh

bench: build
	cmake --build $(BUILD) --target benchmarks -j$(JOBS)
	@mkdir -p $(BUILD)/bench
	@set -e; for b in $(BUILD)/devel/lib/omav_inspection/bench_* $(BUILD)/bench_*; do \
	  [ -x "$$b" ] && [ -f "$$b" ] || continue; n=$$(basename $$b); \
	  echo "== $$n"; $$b --benchmark_out=$(BUILD)/bench/$$n.json --benchmark_out_format=json; done
	@echo "== the chain through the real nodelets (bench/chain_bench.py, about 8 minutes)"
	@$(SETUP) && /usr/bin/python3 bench/chain_bench.py --build $(BUILD) --out $(BUILD)/bench/chain.json
	@echo "JSON results in $(BUILD)/bench/"

ROPE_PULLS := rope_pull_1 rope_pull_2 rope_pull_3 rope_pull_4 rope_pull_5
LAW_CHECKS := law_body_translation law_body_rotation law_tool_frame
CONTACT := push_and_slide tof_servoing contact_ndt contact_ndt_force
# Section VI-F with the paper's K_I and the fast one (issue 13), and the rope pulls 3 and 5 with the fast one.
FORCE := force_eval_1 force_eval_2 force_eval_1_fast force_eval_2_fast
FAST_ROPE := rope_pull_3_fast rope_pull_5_fast
# Issue 16: a rotor fails in hover and during a rope pull; eleven rotors carry the vehicle.
ROTOR_OUT := rotor_out_hover rotor_out_rope_pull
RESULTS ?= $(CURDIR)/results

# The five rope-pull experiments of Section VI-B (realistic: rope, tremor, plant lags, model errors), the law
# checks (clean pulls, every axis, body and tool frame) and the contact experiments (the surface planner's
# missions, Section VI-C), the force evaluation (Section VI-F, its analysis scripts/force_eval.py), headless,
# then the tables (results/*.yaml, *.csv, *.log) and `make report` (results/figures/*.png, results/index.html).
demo: build
	@mkdir -p $(RESULTS)
	@$(SETUP) && for e in $(ROPE_PULLS) $(LAW_CHECKS) $(CONTACT) $(FORCE) $(FAST_ROPE) $(ROTOR_OUT); do \
	  echo "demo: running $$e"; \
	  rm -f $(RESULTS)/$$e.status $(RESULTS)/$$e.yaml; \
	  roslaunch omav_inspection experiment.launch name:=$$e results_dir:=$(RESULTS) \
	    status_file:=$(RESULTS)/$$e.status 2>&1 | tee $(RESULTS)/$$e.log \
	    | sed -nu 's/.*progress: \([^ ]* at [0-9]* of [0-9]* s (sim)\).*/  demo: \1/p'; \
	  grep -q '^ok ' $(RESULTS)/$$e.status 2>/dev/null && [ -f $(RESULTS)/$$e.yaml ] \
	    || { echo "demo: $$e failed ($$(cat $(RESULTS)/$$e.status 2>/dev/null || echo 'no status: the run never started')), see $(RESULTS)/$$e.log"; exit 1; }; \
	  a=$$(scripts/experiment_param.py $$e config/experiments text analysis none) || exit 1; \
	  [ "$$a" = none ] || /usr/bin/python3 scripts/$$a.py $(RESULTS) $$e >> $(RESULTS)/$$e.log 2>&1 \
	    || { echo "demo: the analysis $$a of $$e failed, see $(RESULTS)/$$e.log"; exit 1; }; \
	done
	@/usr/bin/python3 scripts/demo_table.py $(RESULTS) config/experiments --rope $(ROPE_PULLS) --law $(LAW_CHECKS) \
	  --contact $(CONTACT) --force $(FORCE) --compare rope_pull_3:rope_pull_3_fast rope_pull_5:rope_pull_5_fast \
	  --rotor-out $(ROTOR_OUT)
	@$(MAKE) --no-print-directory report

# The figures of whatever $(RESULTS) holds (matplotlib PNGs in $(RESULTS)/figures/) and $(RESULTS)/index.html with
# the tables, every figure and each experiment's status (scripts/report.py). Only reads the results: no build.
report:
	@/usr/bin/python3 scripts/report.py $(RESULTS) config/experiments

# Formats every tracked C++ file in place (`make test` fails on an unformatted one).
format:
	git ls-files '*.cpp' '*.h' '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD)
