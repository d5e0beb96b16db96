#!/usr/bin/env bash
# Installs the Debian packages objrec needs to build, test and benchmark.
# Does nothing when every package is already present. Runs apt-get as root
# directly, otherwise through sudo.
#   --ros   also Debian 12's ROS 1 packages for the objrec_ros node and --bag
#           input (docs/ros.md); they leave OpenCV and PCL as they are
set -euo pipefail
with_ros=0
for arg in "$@"; do
  case $arg in
    --ros) with_ros=1 ;;
    *) echo "install-deps: unknown option $arg (--ros)" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential cmake ninja-build ccache pkg-config clang-format
  clang libclang-rt-14-dev
  libopencv-dev libpcl-dev libsvm-dev libeigen3-dev libsqlite3-dev libsqlitecpp-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)
if [ "$with_ros" -eq 1 ]; then
  packages+=(
    libroscpp-dev libsensor-msgs-dev libstd-msgs-dev libvisualization-msgs-dev
    libmessage-filters-dev libtf2-ros-dev librosbag-storage-dev librosbag-dev
    libcv-bridge-dev libimage-transport-dev libstd-srvs-dev
    python3-genmsg python3-gencpp python3-rosmaster python3-roslaunch python3-rosbag
  )
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
if [ "$(id -u)" -eq 0 ]; then
  sudo_cmd=()
elif command -v sudo >/dev/null 2>&1; then
  sudo_cmd=(sudo)
else
  echo "install-deps: not root and sudo is missing; install as root: ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
