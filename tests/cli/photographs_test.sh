#!/usr/bin/env bash
# A lab's path with no manifest and no truth (issue 11), small config:
# render a unit, copy only its exposure images into a new folder under
# shuffled names, write the unit's design with `omma design`, then
# detect --images, calibrate and export. Judged afterwards against the
# truth by this test alone, the result must be as accurate as the
# simulator route (detect --dataset) on the same images: pair translation
# and pair disparity errors within 1.1x. No input may change.
# Arguments: the omma binary and the configs folder.
set -euo pipefail
omma="$1"
configs="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
hashes() { find "$@" -type f -print0 | sort -z | xargs -0 sha256sum; }

"$omma" simulate --config "$configs/small.json" --out "$work/sim" --render \
  >/dev/null 2>&1 || fail "simulate --render"

# Photographs only: shuffled, renamed, nothing else.
mkdir "$work/photos"
i=0
for f in $(ls "$work/sim/images"/exposure_*.png | sort -r); do
  cp "$f" "$work/photos/IMG_$(( (i * 7) % 24 ))_shot.png"
  i=$((i + 1))
done

# The small config's unit: 2 rings on a 2048 x 2048 sensor.
"$omma" design --name small --rings 2 --sensor_width_px 2048 \
  --sensor_height_px 2048 --out "$work/unit.json" >/dev/null || fail "design"
/usr/bin/python3 - "$work/unit.json" "$work/sim/design.json" <<'PY' || fail "omma design differs from the simulated design.json"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
sys.exit(0 if a == b else 1)
PY
cp "$work/sim/board.json" "$work/board.json"
before="$(hashes "$work/photos" "$work/unit.json" "$work/board.json")"

"$omma" detect --images "$work/photos" --design "$work/unit.json" \
  --board "$work/board.json" --out "$work/det" >"$work/det.txt" 2>&1 \
  || fail "detect --images: $(cat "$work/det.txt")"
for f in manifest.json design.json board.json observations.csv detection.json; do
  [ -s "$work/det/$f" ] || fail "detect --images: $f missing"
done
[ ! -e "$work/det/truth.json" ] || fail "detect --images wrote a truth"
grep -q '"truth"\|"seed"\|"config"' "$work/det/manifest.json" \
  && fail "the manifest of photographs names a truth, seed or config"
grep -q "^24 images (0 skipped)" "$work/det.txt" || fail "$(tail -3 "$work/det.txt")"

"$omma" calibrate --dataset "$work/det" --out "$work/photos.json" \
  --covariance=false >/dev/null 2>&1 || fail "calibrate (photographs)"
for format in opencv kalibr; do
  "$omma" export --calib "$work/photos.json" --format "$format" \
    --out "$work/photos.$format.yaml" >/dev/null || fail "export $format"
done
"$omma" export --calib "$work/photos.json" --format mrcal \
  --out "$work/mrcal" >/dev/null || fail "export mrcal"
[ "$(ls "$work/mrcal" | grep -c '\.cameramodel$')" -eq 19 ] \
  || fail "mrcal export: expected 19 .cameramodel files"
after="$(hashes "$work/photos" "$work/unit.json" "$work/board.json")"
[ "$before" = "$after" ] || fail "an input changed"

# The simulator route on the same images, and the verdicts.
"$omma" detect --dataset "$work/sim" --out "$work/simdet" >/dev/null 2>&1 \
  || fail "detect --dataset"
"$omma" calibrate --dataset "$work/simdet" --out "$work/sim.json" \
  --covariance=false >/dev/null 2>&1 || fail "calibrate (simulator route)"
for route in photos sim; do
  "$omma" eval calib --truth "$work/sim/truth.json" --calib "$work/$route.json" \
    --out "$work/$route-report.json" >/dev/null || fail "eval calib $route"
done
/usr/bin/python3 - "$work" <<'PY' || fail "figures"
import json, sys
work = sys.argv[1]
MAX_RATIO = 1.1  # photographs route / simulator route, medians
photos = json.load(open(work + "/photos-report.json"))["pairs"]
sim = json.load(open(work + "/sim-report.json"))["pairs"]
ok = True
for key in ("translation_error_mm", "disparity_error_2m_px",
            "disparity_error_5m_px", "disparity_error_10m_px"):
    a, b = photos[key]["median"], sim[key]["median"]
    print("%s median: photographs %.4g, simulator route %.4g" % (key, a, b))
    ok = ok and a <= MAX_RATIO * b
sys.exit(0 if ok else 1)
PY
echo "photographs: OK"
