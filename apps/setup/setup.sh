#!/usr/bin/env bash
# Sets up, builds and runs sandbridge on Debian 12.
#
#   bash apps/setup/setup.sh demo   # install packages, build Release, run the default scene
#   bash apps/setup/setup.sh test   # install packages, build Release, run the whole test suite
#   bash apps/setup/setup.sh sanitize  # the sanitizer lanes of CI (.ci/run): the tests labelled
#                                      # asan under ASan + UBSan, those labelled tsan under TSan
#
# Idempotent: packages already installed and an existing build are reused.
set -euo pipefail

mode=${1:-}
case "$mode" in
  demo | test | sanitize) ;;
  *)
    echo "usage: bash apps/setup/setup.sh demo|test|sanitize" >&2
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

# Installs the packages listed in the files given (default: debian-packages.txt) that are missing.
install_missing_packages() {
  local wanted missing=() lists=("${@:-apps/setup/debian-packages.txt}")
  mapfile -t wanted < <(cat "${lists[@]}" | grep -v '^\s*#' | sed '/^\s*$/d')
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

# The sanitizer lanes (CI budget about 8 minutes on two cores, build and run):
#  - asan preset (GCC, Debug, -fsanitize=address,undefined -fno-sanitize-recover=all): the
#    DEM, DEM I/O, SPF and SDP water-element unit tests (label asan). Not the deal.II-side
#    tests (fem, bridge, apps: their sources are most of the Release build's time, more than
#    the budget) nor the SDP rig tests (minutes each under ASan). Any report aborts its test.
#  - tsan preset (clang, LLVM libomp, -fsanitize=thread): the one- and two-thread DEM tests
#    (label tsan) on two OpenMP threads. GCC's libgomp is not built with TSan, so its barriers
#    and reductions are invisible to it; LLVM's libomp with its Archer tool (libarcher.so,
#    loaded through OMP_TOOL_LIBRARIES) reports them to TSan. ignore_noninstrumented_modules
#    keeps TSan out of libomp's own (uninstrumented) internals, as Archer asks.
# The sanitizer options (any report fails its test) are the environment of the asan and tsan
# test presets in CMakePresets.json.
run_sanitizer_lanes() {
  echo "setup: ASan + UBSan lane: building the tests labelled asan in build/asan"
  cmake --preset asan -DSANDBRIDGE_WERROR=ON >/dev/null
  cmake --build build/asan -j "$jobs" --target tests_asan
  ctest --preset asan -L asan -j "$jobs"

  local archer=/usr/lib/llvm-14/lib/libarcher.so  # OMP_TOOL_LIBRARIES of the tsan test preset
  if [ ! -f "$archer" ]; then
    echo "setup: error: $archer (LLVM's OpenMP Archer tool, package libomp-dev) is missing;" \
      "without it TSan cannot see the OpenMP synchronisation" >&2
    exit 1
  fi
  echo "setup: TSan lane: building the tests labelled tsan in build/tsan"
  cmake --preset tsan >/dev/null
  cmake --build build/tsan -j "$jobs" --target tests_tsan
  ctest --preset tsan -L tsan -j "$jobs"
}

if [ "$mode" = sanitize ]; then
  install_missing_packages apps/setup/debian-packages.txt apps/setup/debian-packages-sanitize.txt
  run_sanitizer_lanes
  exit 0
fi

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
