#!/usr/bin/env bash
# Sets up, builds and runs sandbridge on Debian 12.
#
#   bash apps/setup/setup.sh demo   # install packages, build Release, run the default scene
#   bash apps/setup/setup.sh test   # install packages, build Release, run the whole test suite
#
# Idempotent: packages already installed and an existing build are reused.
set -euo pipefail

mode=${1:-}
case "$mode" in
  demo | test) ;;
  *)
    echo "usage: bash apps/setup/setup.sh demo|test" >&2
    exit 2
    ;;
esac

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$repo"

# The scene that `demo` runs: the wellbore hybrid (DEM near the well, FEM far field, flow and a
# drawdown schedule with sand production), about half a minute on two cores.
default_case=cases/wellbore/wellbore.prm
build_dir=build/release
jobs=$(nproc 2>/dev/null || echo 2)

install_missing_packages() {
  local wanted missing=()
  mapfile -t wanted < <(grep -v '^\s*#' apps/setup/debian-packages.txt | sed '/^\s*$/d')
  for pkg in "${wanted[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed'; then
      missing+=("$pkg")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all ${#wanted[@]} Debian packages are installed"
    return
  fi
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null; then sudo=sudo; else
      echo "setup: error: packages are missing (${missing[*]}) and this is not root; run as root or install them" >&2
      exit 1
    fi
  fi
  if ! $sudo apt-get update -q >/tmp/sandbridge-apt-update.log 2>&1; then
    echo "setup: error: 'apt-get update' failed; see /tmp/sandbridge-apt-update.log" >&2
    exit 1
  fi
  if ! DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends \
    "${missing[@]}" >/tmp/sandbridge-apt-install.log 2>&1; then
    tail -20 /tmp/sandbridge-apt-install.log >&2
    echo "setup: error: could not install ${missing[*]}; see /tmp/sandbridge-apt-install.log" >&2
    exit 1
  fi
}

configure_and_build() {
  echo "setup: configuring and building (Release, warnings as errors) in $build_dir"
  cmake --preset release -DSANDBRIDGE_WERROR=ON >/dev/null
  cmake --build "$build_dir" -j "$jobs"
}

install_missing_packages
configure_and_build

case "$mode" in
  demo)
    out=results/$(basename "$default_case" .prm)
    "$build_dir/apps/sandbridge" run "$default_case" --output "$out" --overwrite
    ;;
  test)
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs"
    ;;
esac
