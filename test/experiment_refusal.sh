#!/bin/bash
# SPDX-License-Identifier: BSD-3-Clause
# A run that cannot run must fail, and say why. experiment.launch with a copy of rope_pull_1 whose preset is for
# another arm (tof_servoing, arm_pitch_deg 30, on the 90 deg arm): the controller refuses it at load and the
# lockstep plant would wait for its ~wired forever. experiment_runner must end the run, name the controller and
# its reason, and write "failed: ..." to its ~status_file — roslaunch itself exits 0 whatever a required node
# returns, so the status file is what a script can check. Then the wall-time bound (~max_wall_s) ends a run
# that is too slow, results_dir pointing at the experiment file itself is refused before it is overwritten, and
# a normal run reports "ok <results yaml>".
# Usage: experiment_refusal.sh <build dir> (ctest: test/CMakeLists.txt). Its own master on a free port.
build=$1
export PATH=/usr/bin:$PATH
source "$build/devel/setup.bash"  # (its profile scripts are not written for set -u)
set -u
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
experiments=$(rospack find omav_inspection)/config/experiments
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port ROS_LOG_DIR=$work/log
mkdir -p "$work/experiments" "$work/results"
sed 's/^name: rope_pull_1/name: refused_preset/; s/^preset: rope_pull_1/preset: tof_servoing/' \
  "$experiments/rope_pull_1.yaml" > "$work/experiments/refused_preset.yaml"
grep -q '^preset: tof_servoing' "$work/experiments/refused_preset.yaml" || { echo "FAIL: no preset to replace"; exit 1; }
cp "$experiments/rope_pull_1.yaml" "$work/experiments/"
cat > "$work/run.launch" <<LAUNCH
<launch>
  <arg name="name"/>
  <arg name="max_wall_s" default="300"/>
  <arg name="max_real_time_factor" default="0"/>
  <arg name="results_dir" default="$work/results"/>
  <include file="\$(find omav_inspection)/launch/experiment.launch">
    <arg name="name" value="\$(arg name)"/>
    <arg name="experiments_dir" value="$work/experiments"/>
    <arg name="results_dir" value="\$(arg results_dir)"/>
  </include>
  <param name="experiment_runner/status_file" value="$work/status"/>
  <param name="experiment_runner/max_wall_s" value="\$(arg max_wall_s)"/>
  <param name="plant_sim/lockstep_max_real_time_factor" value="\$(arg max_real_time_factor)" type="double"/>
</launch>
LAUNCH

failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# run <experiment> [max_wall_s] [results_dir] [max_real_time_factor]: the status line in $status, the wall time
# in $elapsed
run() {
  rm -f "$work/status"
  local start=$SECONDS
  timeout -s INT 400 roslaunch -p "$port" "$work/run.launch" name:="$1" max_wall_s:="${2:-300}" \
    results_dir:="${3:-$work/results}" max_real_time_factor:="${4:-0}" > "$work/$1.log" 2>&1
  local rc=$?
  elapsed=$((SECONDS - start))
  status=$(head -n 1 "$work/status" 2>/dev/null)
  echo "$1: roslaunch exit $rc after $elapsed s; status: $status"
}

run refused_preset
[[ $status == failed:* ]] || fail "a refused preset did not fail the run"
# the controller, the surface planner and the recorder all refuse the preset; whichever reports first names it and
# the reason (under make test-asan the planner came first)
[[ $status == *tof_servoing*arm_pitch_deg\ =\ 30*90\ deg* ]] || fail "the refusal is not named: $status"
[[ $status == *impedance_controller*refusing* || $status == *surface_planner*refusing* || $status == *recorder*error* ]] \
  || fail "no refusing nodelet named: $status"
((elapsed < 200)) || fail "the refused run took $elapsed s: the runner did not end it"
grep -q "the run FAILED" "$work/refused_preset.log" || fail "the runner printed no failure"

run rope_pull_1 300 "$work/experiments"  # results_dir = the file's own directory: it would overwrite the file
[[ $status == failed:*overwrite\ the\ experiment\ file* ]] || fail "results onto the experiment file not refused: $status"
cmp -s "$experiments/rope_pull_1.yaml" "$work/experiments/rope_pull_1.yaml" || fail "the experiment file was changed"
((elapsed < 200)) || fail "the refused run took $elapsed s: the runner did not end it"

# paced to real time, so the 48 s run cannot beat the 2 s bound however fast the stack is (unpaced it ran in 2 s)
run rope_pull_1 2 "$work/results" 1
[[ $status == "failed: not finished within"* ]] || fail "the wall-time bound did not end the run: $status"

run rope_pull_1
[[ $status == "ok $work/results/rope_pull_1.yaml" ]] || fail "a normal run did not report ok: $status"
[[ -f $work/results/rope_pull_1.yaml ]] || fail "a normal run wrote no results"

if ((failures > 0)); then
  for f in "$work"/*.log; do echo "---- $f"; tail -n 30 "$f"; done
  exit 1
fi
echo "experiment_refusal: all cases passed"
