#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# make fuzz: the libFuzzer targets of test/fuzz, built with Debian's clang in build-fuzz/ (the project instrumented
# with -fsanitize=fuzzer-no-link,address,undefined), each run for FUZZ_RUNS inputs (default 10^6) from its seed
# corpus, at most FUZZ_MAX_S seconds (default 2400: fuzz_yaml runs about 800 inputs/s beside another target). Prints one line per target (runs, speed, corpus, verdict)
# and fails if any target crashed, broke an invariant, leaked, hit a sanitizer or ran fewer than FUZZ_RUNS
# inputs. A finding is saved as build-fuzz/fuzz/findings/<target>/crash-*; replay it with
#   build-fuzz/devel/lib/omav_inspection/<target> <file>
# Environment: FUZZ_RUNS, FUZZ_MAX_S, FUZZ_TARGETS (space separated), FUZZ_BUILD (build-fuzz), JOBS (2).
set -uo pipefail
export PATH=/usr/bin:$PATH
cd "$(dirname "$0")/.."
BUILD=${FUZZ_BUILD:-build-fuzz}
RUNS=${FUZZ_RUNS:-1000000}
MAX_S=${FUZZ_MAX_S:-2400}
JOBS=${JOBS:-2}
TARGETS=${FUZZ_TARGETS:-fuzz_allocator fuzz_controller fuzz_estimator fuzz_conversions fuzz_yaml fuzz_surface}
FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g"

if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOMAV_FUZZ=ON \
    -DCATKIN_ENABLE_TESTING=OFF -DCMAKE_C_FLAGS="$FLAGS" -DCMAKE_CXX_FLAGS="$FLAGS" > "$BUILD.configure.log" 2>&1 \
    || { echo "fuzz: cmake failed, see $BUILD.configure.log"; exit 1; }
fi
cmake --build "$BUILD" --target fuzz_targets -j"$JOBS" > "$BUILD/fuzz_build.log" 2>&1 \
  || { tail -30 "$BUILD/fuzz_build.log"; echo "fuzz: build failed, see $BUILD/fuzz_build.log"; exit 1; }

bin_dir="$BUILD/devel/lib/omav_inspection"
out="$BUILD/fuzz"
mkdir -p "$out"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# One target: its run, then one line of the table in $out/<target>.row (exit status 0 only if it passed).
run_target() {
  local t=$1 work="$out/corpus/$1" findings="$out/findings/$1/" max_len=4096 seeds=("test/fuzz/corpus/$1")
  mkdir -p "$work" "$findings"
  case $t in
    fuzz_yaml) seeds=(config config/scenes config/experiments) ;;
    fuzz_surface) max_len=10000 ;;
  esac
  local log="$out/$t.log" start rc secs done_runs speed corpus verdict
  start=$(date +%s)
  "$bin_dir/$t" -runs="$RUNS" -max_total_time="$MAX_S" -max_len="$max_len" -timeout=10 -rss_limit_mb=4096 \
    -artifact_prefix="$findings" -print_final_stats=1 "$work" "${seeds[@]}" > "$log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  done_runs=$(grep -oE 'Done [0-9]+ runs' "$log" | tail -1 | grep -oE '[0-9]+' || true)
  speed=$(grep -oE 'stat::average_exec_per_sec: *[0-9]+' "$log" | grep -oE '[0-9]+$' || true)
  corpus=$(ls "$work" | wc -l)
  verdict=ok
  if [ $rc -ne 0 ]; then verdict="FINDING (exit $rc): see $log and $findings"
  elif [ "${done_runs:-0}" -lt "$RUNS" ]; then verdict="TOO FEW RUNS (time limit $MAX_S s)"; fi
  printf '%-18s %10s %9s %9s %8s  %s\n' "$t" "${done_runs:-0}" "${speed:-0}" "$corpus" "$secs" "$verdict" > "$out/$t.row"
  [ "$verdict" = ok ]
}

# JOBS targets at a time (one process each: libFuzzer is single-threaded)
running=0
for t in $TARGETS; do
  run_target "$t" &
  running=$((running + 1))
  if [ $running -ge "$JOBS" ]; then wait -n; running=$((running - 1)); fi
done
wait
failed=0
printf '%-18s %10s %9s %9s %8s  %s\n' target runs "exec/s" corpus "time s" verdict
for t in $TARGETS; do
  cat "$out/$t.row"
  grep -q '  ok$' "$out/$t.row" || failed=1
done
[ $failed -eq 0 ] && echo "fuzz: every target ran $RUNS inputs without a finding" || echo "fuzz: FAILED"
exit $failed
