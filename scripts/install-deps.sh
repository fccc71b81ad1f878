#!/usr/bin/env bash
# Installs radcal's build and test dependencies from Debian 12 packages.
# Idempotent and fast when everything is present: apt runs only for missing packages.
set -euo pipefail

# Every package the build, the tests, the benchmarks and the fuzz build use; a new Debian 12 image
# lacks most of them. Tools the scripts call beyond these (bash, coreutils' split, findutils,
# grep, sed, dpkg-query) are part of every Debian system. ccache is used when a build asks for it
# (CMAKE_CXX_COMPILER_LAUNCHER) but never required.
packages=(
  # toolchain and build
  cmake ninja-build g++ pkg-config git
  # core libraries
  libeigen3-dev libceres-dev libopencv-dev
  libspdlog-dev nlohmann-json3-dev libyaml-cpp-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # format check (clang-format) and the libFuzzer build (clang++-14 with its sanitizer runtimes)
  clang-format clang-14 libclang-rt-14-dev
  # ROS bag chunk compression
  libbz2-dev liblz4-dev
  # fiducials, LCM (lcm-gen at build time), Cyclone DDS
  libapriltag-dev liblcm-dev liblcm-bin libglib2.0-dev cyclonedds-dev cyclonedds-tools
  # the GStreamer elements the camera capture test's pipeline uses (videotestsrc, videoconvert,
  # appsink); OpenCV's GStreamer backend brings only the GStreamer libraries, not these plugins
  gstreamer1.0-plugins-base
  # sd_notify readiness and watchdog for the daemon
  libsystemd-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
