#!/usr/bin/env bash
# scripts/demo on the small unit, with the omma program already built:
# every stage must run and the report must be written.
# Arguments: the source tree and the build tree.
set -euo pipefail
root="$1"
build="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
OMMA_BUILD_DIR="$build" OMMA_DEMO_DIR="$work/out" OMMA_DEMO_PREBUILT=1 \
  OMMA_DEMO_CONFIG="$root/datasets-synthetic/configs/small.json" \
  "$root/scripts/demo" >"$work/log" 2>&1 || fail "scripts/demo failed: $(tail -5 "$work/log")"
for file in small/manifest.json calib-zhang-pairs.json calib-global.json \
    calib-planned.json calib-planned-far.json distance/distance.json \
    inspect-global/index.html reconstruct-global/reconstruction.json \
    depth/depth.json report/report.md; do
  [ -s "$work/out/$file" ] || fail "the demo did not write $file"
done
grep -q "^== done" "$work/log" || fail "the demo did not reach its end"
echo "demo: every stage ran on the small unit"
