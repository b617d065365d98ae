#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# make test-asan: the whole suite built with AddressSanitizer and UndefinedBehaviorSanitizer in build-asan/.
#  1. every gtest binary, run directly, with leak detection on;
#  2. everything else under ctest (rostests, closed-loop runs, the fault suite, the Python tests). Their nodelets
#     are loaded into Debian's uninstrumented `nodelet` binary, so the sanitizer runtimes are preloaded into it
#     (LD_PRELOAD=libasan.so:libubsan.so) by a wrapper, $BUILD/devel/lib/nodelet/nodelet, which roslaunch finds
#     first (the first catkin workspace on CMAKE_PREFIX_PATH) and which execs /usr/lib/nodelet/nodelet. Not
#     into every process: a Python launcher (rostest, roslaunch) with ASan loaded forked a child that deadlocked
#     before its exec (fault_stamp_lag hung 9 minutes). The project's own executables are instrumented. Leak
#     detection is off here: ROS's class_loader and the nodelets' singletons keep memory to the end by design.
# Every report is written to build-asan/sanitizer/ (log_path) and the first error stops its process
# (halt_on_error, -fno-sanitize-recover): any report, or any failing test, fails the target.
# Environment: ASAN_BUILD (build-asan), JOBS (2), ASAN_CTEST_ARGS (extra ctest arguments, e.g. "-R fault_"),
# ASAN_BUILD_ONLY=1 (build, run nothing).
set -uo pipefail
export PATH=/usr/bin:$PATH
cd "$(dirname "$0")/.."
BUILD=${ASAN_BUILD:-build-asan}
JOBS=${JOBS:-2}
# EIGEN_MALLOC_ALREADY_ALIGNED=1: under __SANITIZE_ADDRESS__ Eigen switches to its own aligned malloc (an offset
# stored before the block), while Debian's uninstrumented PCL uses glibc's (16-byte aligned on x86_64, as Eigen needs
# without AVX). A cloud grown inside libpcl_io and freed here was then read 8 bytes before its block, in every
# SurfaceEstimator's destructor (a report of the mismatch, not of the flight code). The flag keeps both sides on malloc.
SAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCATKIN_ENABLE_TESTING=ON -DCMAKE_C_FLAGS="$SAN" \
    -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" > "$BUILD.configure.log" 2>&1 \
    || { echo "test-asan: cmake failed, see $BUILD.configure.log"; exit 1; }
fi
{ cmake --build "$BUILD" -j"$JOBS" && cmake --build "$BUILD" --target tests -j"$JOBS"; } > "$BUILD/asan_build.log" 2>&1 \
  || { tail -30 "$BUILD/asan_build.log"; echo "test-asan: build failed, see $BUILD/asan_build.log"; exit 1; }

[ "${ASAN_BUILD_ONLY:-0}" = 1 ] && { echo "test-asan: built in $BUILD"; exit 0; }
reports="$PWD/$BUILD/sanitizer"
rm -rf "$reports"
mkdir -p "$reports"
failed=0
# 1. gtests, instrumented executables, leaks checked
export UBSAN_OPTIONS="log_path=$reports/ubsan:print_stacktrace=1:halt_on_error=1"
gtests=0
for t in "$BUILD"/devel/lib/omav_inspection/test_*; do
  [ -x "$t" ] && [ -f "$t" ] || continue
  gtests=$((gtests + 1))
  if ! ASAN_OPTIONS="log_path=$reports/asan:detect_leaks=1:halt_on_error=1" "$t" > "$reports/$(basename "$t").out" 2>&1; then
    echo "test-asan: $(basename "$t") failed (see $reports/$(basename "$t").out)"
    failed=1
  fi
done
echo "test-asan: $gtests gtest binaries run (leaks checked)"
# 2. the rest under ctest, the runtimes preloaded into the nodelet processes by the wrapper
preload="$(gcc -print-file-name=libasan.so):$(gcc -print-file-name=libubsan.so)"
mkdir -p "$BUILD/devel/lib/nodelet"
cat > "$BUILD/devel/lib/nodelet/nodelet" <<WRAPPER
#!/bin/sh
# written by scripts/test_asan.sh: Debian's nodelet with the sanitizer runtimes for the instrumented nodelets
LD_PRELOAD="$preload" exec /usr/lib/nodelet/nodelet "\$@"
WRAPPER
chmod +x "$BUILD/devel/lib/nodelet/nodelet"
# shellcheck disable=SC1090
set +u  # ROS's profile scripts read unset variables (ROS_DISTRO)
source "$BUILD/devel/setup.bash"
set -u
found_nodelet=$(/usr/bin/python3 -c "import roslib.packages as p; print(p.find_node('nodelet', 'nodelet')[0])")
[ "$found_nodelet" = "$PWD/$BUILD/devel/lib/nodelet/nodelet" ] \
  || { echo "test-asan: roslaunch would start $found_nodelet, not the wrapper"; exit 1; }
if ! ASAN_OPTIONS="log_path=$reports/asan:detect_leaks=0:halt_on_error=1" \
  ctest --test-dir "$BUILD" -j"$JOBS" -E "_gtest_" --output-on-failure ${ASAN_CTEST_ARGS:-} > "$reports/ctest.out" 2>&1; then
  echo "test-asan: ctest failed (see $reports/ctest.out):"
  grep -E "\(Failed\)|\(Timeout\)|\(SEGFAULT\)|Exception" "$reports/ctest.out" | head -30
  failed=1
fi
grep -E "tests passed|tests failed" "$reports/ctest.out"
found=$(ls "$reports" | grep -E "^(asan|ubsan)\." || true)
if [ -n "$found" ]; then
  echo "test-asan: sanitizer reports:"
  for f in $found; do echo "== $f"; head -40 "$reports/$f"; done
  failed=1
fi
[ $failed -eq 0 ] && echo "test-asan: clean (no sanitizer report, every test passed)" || echo "test-asan: FAILED"
exit $failed
