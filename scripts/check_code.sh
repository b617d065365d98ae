#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Static checks of the source tree, run by ctest (so `make test` fails on them):
#   check_code.sh format     every tracked C++ file is formatted as .clang-format says (clang-format --dry-run)
#   check_code.sh ros-free   the core (include/, src/) includes no ROS header: it must build without ROS
set -euo pipefail
cd "$(dirname "$0")/.."
cpp_files() { git ls-files '*.cpp' '*.h' '*.hpp' 2>/dev/null || find include src nodelets test bench tools -name '*.cpp' -o -name '*.h'; }
case "${1:-}" in
  format)
    command -v clang-format >/dev/null || { echo "check_code: clang-format is not installed (make deps)" >&2; exit 1; }
    bad=()
    while IFS= read -r f; do
      clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
    done < <(cpp_files)
    if [ ${#bad[@]} -gt 0 ]; then
      echo "check_code: not formatted (run 'make format'):" >&2
      printf '  %s\n' "${bad[@]}" >&2
      exit 1
    fi
    echo "check_code: $(cpp_files | wc -l) files formatted"
    ;;
  ros-free)
    hits=$(grep -rnE '#include *[<"](ros|nodelet|pluginlib|roscpp|tf2_ros|diagnostic_updater|dynamic_reconfigure|[a-z_]+_msgs|[a-z_]+_srvs)/' include src || true)
    if [ -n "$hits" ]; then
      echo "check_code: the core includes ROS headers (move that into nodelets/):" >&2
      echo "$hits" >&2
      exit 1
    fi
    echo "check_code: include/ and src/ include no ROS header"
    ;;
  *)
    echo "usage: check_code.sh format|ros-free" >&2
    exit 2
    ;;
esac
