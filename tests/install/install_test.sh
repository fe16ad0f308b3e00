#!/usr/bin/env bash
# omma as a library others link: install the build into a prefix, build a
# small consumer against it with find_package(omma) alone, and run it on a
# calibration omma wrote (it triangulates a point back to 1e-6).
# Arguments: cmake, the build folder, the consumer's source folder, the
# omma binary, the configs folder and the consumer's extra link flags
# (the sanitizers', for a sanitized build; may be empty).
set -euo pipefail
cmake_bin="$1"
build="$2"
consumer="$3"
omma="$4"
configs="$5"
link_flags="${6:-}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$cmake_bin" --install "$build" --prefix "$work/prefix" >"$work/install.log" \
  || fail "install: $(tail -5 "$work/install.log")"
[ -f "$work/prefix/lib/cmake/omma/ommaConfig.cmake" ] || fail "no ommaConfig.cmake"
[ -f "$work/prefix/include/omma/model/calibration.h" ] || fail "no headers"
[ -x "$work/prefix/bin/omma" ] || fail "no omma program"
"$cmake_bin" -S "$consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_EXE_LINKER_FLAGS="$link_flags" \
  >"$work/configure.log" 2>&1 \
  || fail "configure the consumer: $(tail -20 "$work/configure.log")"
"$cmake_bin" --build "$work/consumer" -j2 >"$work/build.log" 2>&1 \
  || fail "build the consumer: $(tail -20 "$work/build.log")"
"$omma" simulate --config "$configs/small.json" --out "$work/d" >/dev/null 2>&1 \
  || fail "simulate"
"$omma" calibrate --dataset "$work/d" --out "$work/c.json" --covariance=false \
  >/dev/null 2>&1 || fail "calibrate"
"$work/consumer/omma_consumer" "$work/c.json" || fail "the consumer"
echo "install: OK"
