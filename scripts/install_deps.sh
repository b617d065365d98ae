#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Installs the Debian packages omav_inspection needs, only those missing (idempotent; seconds when all
# are present). Needs root (CI runs as root) or sudo. Debian 12 ships ROS 1 in /usr: no /opt/ros, no rosdep.
set -euo pipefail
export PATH=/usr/bin:$PATH

PACKAGES=(
  build-essential cmake pkg-config
  ros-base-dev catkin python3-rostest librostest-dev python3-roslaunch python3-rosbag
  librosbag-dev librosbag-storage-dev libtopic-tools-dev
  libnodelet-dev libnodeletlib-dev libnodeletlib-tools python3-nodelet
  libtf2-ros-dev libtf2-eigen-dev libtf2-geometry-msgs-dev
  libpcl-dev libpcl-conversions-dev libpcl-ros-dev libopencv-dev libcv-bridge-dev libimage-geometry-dev
  libeigen3-dev
  ros-sensor-msgs ros-geometry-msgs ros-visualization-msgs ros-nav-msgs ros-trajectory-msgs
  ros-message-generation ros-message-runtime ros-std-srvs libstd-srvs-dev
  python3-dynamic-reconfigure libdynamic-reconfigure-config-init-mutex-dev
  libdiagnostic-aggregator-tools libdiagnostic-aggregator-dev rosdiagnostic python3-diagnostic-msgs
  libdiagnostic-updater-dev libactionlib-dev libactionlib-msgs-dev ros-actionlib-msgs python3-actionlib ros-robot-state-publisher liburdf-dev liburdfdom-dev
  libgtest-dev libbenchmark-dev libyaml-cpp-dev libmujoco-dev
  python3-yaml python3-numpy python3-scipy python3-matplotlib python3-pil clang-format
  clang libclang-rt-14-dev
  rviz xvfb
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "deps: all ${#PACKAGES[@]} Debian packages present"
  exit 0
fi

echo "deps: installing ${#missing[@]} missing packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null; then SUDO=sudo; else
    echo "deps: not root and no sudo; install as root: apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
