#!/usr/bin/env bash
# Installs the Debian 12 packages fruitmesh builds with (docs/architecture.md, "Building on
# Debian 12"), as root or through sudo, and only those that are missing.
#   scripts/install-deps.sh          build and test dependencies
#   scripts/install-deps.sh --fuzz   also clang and its sanitizer/fuzzer runtimes (for
#                                    scripts/run-fuzz.sh and scripts/sanitize.sh; --sanitize
#                                    is the same)
#   scripts/install-deps.sh --peers  also Open3D and PCL, for the comparison scripts in bench/
set -euo pipefail

packages=(cmake g++ make ccache libcgal-dev libopenmesh-dev libeigen3-dev libembree-dev
  libopencv-dev libpng-dev libjpeg-dev libtet1.5-dev libtbb-dev libgtest-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libnanoflann-dev libgmp-dev libmpfr-dev python3 chromium
  pybind11-dev python3-dev python3-pytest python3-numpy clang-format)
for arg in "$@"; do
  case "$arg" in
    --fuzz | --sanitize) packages+=(clang libclang-rt-14-dev) ;;
    --peers) packages+=(python3-open3d libpcl-dev) ;;
    *) echo "install-deps.sh: unknown option '$arg'" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi

sudo=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo > /dev/null || { echo "install-deps.sh: run as root or install sudo" >&2; exit 1; }
  sudo=(sudo)
fi
echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
