#!/usr/bin/env bash
# From raw images to a calibration (issue 7), small config: render every
# exposure, detect the CALTag corners through the sub-images, judge them
# against the true corners (>= 99 % of the corners beside a decodable
# marker, no wrong id, RMS <= 0.1 px), calibrate from them and from the
# corner-level simulation of the same unit, and require the detected
# calibration's pair and intrinsic errors within 1.25x of the corner-level
# one's. A truncated image is skipped by name while the others go on.
# Arguments: the omma binary and the configs folder.
set -euo pipefail
omma="$1"
configs="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Inputs are never modified: the sha256 of every input file, taken once
# and compared after each stage.
hashes() { find "$@" -type f -print0 | sort -z | xargs -0 -r sha256sum; }

"$omma" simulate --config "$configs/small.json" --out "$work/d" --render \
  >/dev/null 2>&1 || fail "simulate --render"
inputs="$(hashes "$configs" "$work/d")"
check_inputs() { [ "$(hashes "$configs" "$work/d")" = "$inputs" ] || fail "an input changed ($1)"; }
"$omma" detect --dataset "$work/d" --out "$work/det" >"$work/det.txt" 2>"$work/det.err" \
  || fail "detect: $(cat "$work/det.err")"
for f in manifest.json board.json truth.json observations.csv detection.json detection_errors.json; do
  [ -s "$work/det/$f" ] || fail "detect --dataset: $f missing"
done
check_inputs detect

"$omma" calibrate --dataset "$work/d" --out "$work/corners.json" --covariance=false \
  >/dev/null 2>&1 || fail "calibrate (corner level)"
"$omma" calibrate --dataset "$work/det" --out "$work/detected.json" --covariance=false \
  >/dev/null 2>&1 || fail "calibrate (detected)"
"$omma" eval calib --truth "$work/d/truth.json" --calib "$work/corners.json" \
  --out "$work/corners-report.json" >/dev/null
"$omma" eval calib --truth "$work/d/truth.json" --calib "$work/detected.json" \
  --out "$work/detected-report.json" >/dev/null
check_inputs "calibrate, eval"

/usr/bin/python3 - "$work" <<'PY' || fail "figures"
import json, sys
work = sys.argv[1]
MIN_RECALL = 0.99        # of the corners beside a decodable marker
MAX_RMS_PX = 0.1         # detected against true corners, per coordinate
MAX_ERROR_RATIO = 1.25   # detected calibration / corner-level calibration
e = json.load(open(work + "/det/detection_errors.json"))
print("recall %.4f, wrong %d, rms %.4f px" % (e["recall"], e["wrong"], e["rms_px"]))
ok = e["recall"] >= MIN_RECALL and e["wrong"] == 0 and e["rms_px"] <= MAX_RMS_PX
corners = json.load(open(work + "/corners-report.json"))
detected = json.load(open(work + "/detected-report.json"))
for group, key in (("pairs", "rotation_error_deg"), ("pairs", "translation_error_mm"),
                   ("eyes", "fx_relative_error"), ("eyes", "principal_point_error_px")):
    a = detected[group][key]["median"]
    b = corners[group][key]["median"]
    print("%s median: detected %.4g, corner level %.4g" % (key, a, b))
    ok = ok and a <= MAX_ERROR_RATIO * b
sys.exit(0 if ok else 1)
PY

# A truncated, an empty and a wrong-size image are named and skipped; the
# rest is detected.
cp -r "$work/d" "$work/broken"
head -c 2000 "$work/d/images/exposure_0003.png" >"$work/broken/images/exposure_0003.png"
: >"$work/broken/images/exposure_0004.png"
"$omma" board --out "$work/broken/images/exposure_0005.png" --rows 2 --cols 2 \
  --dpi 20 --board-json "$work/small-board.json" >/dev/null
broken="$(hashes "$work/broken")"
"$omma" detect --dataset "$work/broken" --out "$work/broken-det" >"$work/b.txt" 2>"$work/b.err" \
  || fail "detect with a truncated image failed: $(cat "$work/b.err")"
for n in 3 4 5; do
  grep -q "exposure_000$n.png" "$work/b.txt" || fail "skipped image $n not named: $(cat "$work/b.txt")"
done
grep -q "^24 images (3 skipped)" "$work/b.txt" || fail "skip count: $(cat "$work/b.txt")"
grep -q '"images_skipped": 3' "$work/broken-det/detection.json" || fail "detection.json skip count"
[ "$(hashes "$work/broken")" = "$broken" ] || fail "detect changed its input"
echo "raw pipeline: OK"
