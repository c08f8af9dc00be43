#!/bin/sh
# navgw set-up and entry points. Idempotent; run as root or as a user with sudo.
#
#   ./setup.sh demo    install dependencies, build, and run the demo: a simulated drive played onto vcan0
#                      (User-Mode Linux if this kernel has no CAN), navgw run navigating from it, its
#                      frames captured, decoded and compared with the truth; files in build/demo
#   ./setup.sh test    install dependencies, build with warnings as errors, and run every test: unit tests
#                      (also under ASan+UBSan with clang), vcan tests in a real kernel, fuzzers for a
#                      bounded time, and the formatting check
#   ./setup.sh deps    only install the Debian packages
#   ./setup.sh build   deps + release build in build/release
#   ./setup.sh package deps + the Debian package build/package/navgw_<version>_<arch>.deb (checked by lintian)
#
# Environment: NAVGW_JOBS (parallel jobs, default: number of cores), NAVGW_FUZZ_SECONDS (per fuzzer,
# default 20), NAVGW_DEMO_SECONDS (length of the demo drive, default 60).
set -eu
cd "$(dirname "$0")"
root=$(pwd)
jobs=${NAVGW_JOBS:-$(nproc)}
# Every build goes through ccache: a rerun, and the test selfcontained.clone_real_data (which builds a
# fresh clone of the repository at the same depth below build/), reuse the objects already compiled.
export CCACHE_DIR="${CCACHE_DIR:-$root/build/ccache}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
cache=-DCMAKE_CXX_COMPILER_LAUNCHER=ccache

# Build tools and libraries, all Debian packages. Why each library: see README "Dependencies".
packages="g++ clang clang-format cmake ninja-build pkg-config
  libboost-dev libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
  libtomlplusplus-dev libcli11-dev libspdlog-dev libfmt-dev libsystemd-dev libclang-rt-14-dev
  can-utils python3 python3-can user-mode-linux kmod iproute2 procps xz-utils git
  dpkg-dev lintian ccache"

step() { printf '\n==> %s\n' "$*"; }

install_deps() {
  missing=""
  for p in $packages; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing="$missing $p"
    fi
  done
  if [ -z "$missing" ]; then
    step "dependencies: all $(echo $packages | wc -w) Debian packages already installed"
    return
  fi
  if [ "$(id -u)" -eq 0 ]; then
    sudo=""
  elif command -v sudo >/dev/null 2>&1; then
    sudo="sudo"
  else
    echo "setup.sh: need root or sudo to install:$missing" >&2
    exit 1
  fi
  step "installing Debian packages:$missing"
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -q
  # shellcheck disable=SC2086
  $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $missing
}

configure_build() {  # dir, extra cmake args...
  dir=$1
  shift
  cmake -S "$root" -B "$dir" -G Ninja "$cache" "$@" >"$dir.configure.log" 2>&1 || { cat "$dir.configure.log"; exit 1; }
  cmake --build "$dir" -j "$jobs"
}

build_release() {
  mkdir -p build
  step "building build/release (g++, warnings as errors)"
  configure_build build/release -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=g++ -DNAVGW_WERROR=ON
}

check_format() {
  step "checking formatting (clang-format, .clang-format)"
  files=$(git ls-files '*.cpp' '*.hpp' 2>/dev/null || find can_protocol nav gateway vcan_tests -name '*.[ch]pp')
  # shellcheck disable=SC2086
  clang-format --dry-run --Werror $files
}

run_tests() {
  check_format
  build_release
  step "unit and vcan tests (build/release)"
  ctest --test-dir build/release --output-on-failure -j "$jobs" --timeout 600
  step "building build/asan (clang, ASan+UBSan, warnings as errors)"
  # -O1 with line tables: the sanitizers find the same faults and report source lines, the physics tests
  # stay fast, and the build takes far less time than a debug one.
  cmake -S "$root" -B build/asan -G Ninja "$cache" -DCMAKE_BUILD_TYPE=Release \
    "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -gline-tables-only -DNDEBUG" -DCMAKE_CXX_COMPILER=clang++ -DNAVGW_WERROR=ON \
    -DNAVGW_SANITIZE=ON -DNAVGW_BUILD_BENCHMARKS=OFF >build/asan.configure.log 2>&1 \
    || { cat build/asan.configure.log; exit 1; }
  cmake --build build/asan -j "$jobs"
  step "unit tests under ASan+UBSan"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/asan --output-on-failure -j "$jobs" -L unit --timeout 900
  step "fuzzers (clang libFuzzer), ${NAVGW_FUZZ_SECONDS:-20} s each"
  # module/target: each target's seed corpus is <module>/fuzz/corpus/<name without fuzz_, up to its first _>.
  fuzzers="can_protocol/fuzz_dbc_parser can_protocol/fuzz_candump_reader gateway/fuzz_config_loader
    tools/fuzz_column_expression"
  cmake -S "$root" -B build/fuzz -G Ninja "$cache" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
    -DNAVGW_BUILD_FUZZERS=ON -DNAVGW_BUILD_TESTS=OFF -DNAVGW_BUILD_BENCHMARKS=OFF >build/fuzz.configure.log 2>&1 \
    || { cat build/fuzz.configure.log; exit 1; }
  # shellcheck disable=SC2086
  cmake --build build/fuzz -j "$jobs" --target $(for f in $fuzzers; do printf '%s ' "${f#*/}"; done)
  for entry in $fuzzers; do
    module=${entry%%/*}
    name=${entry#*/}
    fuzzer=$(find build/fuzz -type f -name "$name" -perm -u+x | head -n 1)
    corpus=${name#fuzz_}
    corpus_seed="$root/$module/fuzz/corpus/${corpus%%_*}"
    work="build/fuzz/corpus-$name"
    mkdir -p "$work"
    step "fuzzing $name"
    seeds=""
    [ -d "$corpus_seed" ] && seeds=$corpus_seed
    # shellcheck disable=SC2086
    if ! "$fuzzer" -max_total_time="${NAVGW_FUZZ_SECONDS:-20}" -print_final_stats=1 \
         -artifact_prefix="build/fuzz/$name-" "$work" $seeds >"build/fuzz/$name.log" 2>&1; then
      tail -n 60 "build/fuzz/$name.log"
      echo "setup.sh: $name found a failure; add the artifact to $corpus_seed as a regression input" >&2
      exit 1
    fi
    tail -n 4 "build/fuzz/$name.log"
  done
  step "all tests passed"
}

case "${1:-}" in
  deps) install_deps ;;
  build) install_deps; build_release ;;
  demo)
    install_deps
    build_release
    navgw=build/release/cli/navgw
    demo=build/demo
    seconds=${NAVGW_DEMO_SECONDS:-60}
    rm -rf "$demo"
    mkdir -p "$demo"
    step "demo 1/4: simulating a ${seconds} s urban drive (navgw sim: wheels, IMU, baro, magnetometer, gear, steering)"
    "$navgw" sim urban --duration "$seconds" --out-log "$demo/drive.log" --truth "$demo/truth.csv"
    step "demo 2/4: live on vcan0 (real kernel SocketCAN; User-Mode Linux when this kernel has no CAN):" \
      "canplayer plays the drive, navgw run navigates, candump records the bus"
    vcan_tests/vcan_run.sh --timeout $((seconds + 120)) -- gateway/scripts/vcan_demo.sh "$root/$navgw" "$root/$demo"
    step "demo 3/4: the last navigation frames on the bus, decoded (navgw dbc decode, dbc/nav_output.dbc)"
    grep -E ' vcan0 60[0-9A-F]#' "$demo/capture.log" | tail -n 16 |
      "$navgw" dbc decode dbc/nav_output.dbc - --format text --quiet
    step "demo 4/4: the captured solution against the truth (navgw log evaluate)"
    "$navgw" log evaluate "$demo/capture.log" --interface vcan0 --align-to "$demo/drive.log" \
      --truth "$demo/truth.csv" --out "$demo/evaluation"
    echo "plots: $demo/evaluation/trajectory.svg (map, solution vs truth), $demo/evaluation/errors.svg"
    ;;
  test) install_deps; run_tests ;;
  package)
    install_deps
    mkdir -p build
    step "building build/package (g++, release, no tests) and its Debian package (cpack -G DEB)"
    configure_build build/package -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=g++ -DNAVGW_WERROR=ON \
      -DNAVGW_BUILD_TESTS=OFF -DNAVGW_BUILD_BENCHMARKS=OFF
    rm -f build/package/navgw_*.deb
    (cd build/package && cpack -G DEB >../package.cpack.log 2>&1) || { cat build/package.cpack.log; exit 1; }
    deb=$(ls build/package/navgw_*.deb)
    step "lintian $deb"
    lintian --fail-on error --tag-display-limit 0 "$deb"
    dpkg-deb --field "$deb" Package Version Architecture Depends
    echo "install on the target: sudo apt install ./$(basename "$deb")   (README, \"Deployment\")"
    ;;
  *)
    sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
