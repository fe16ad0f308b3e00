#!/usr/bin/env bash
# The omma program end to end on the small config: simulate (with one raw
# image), calibrate with both methods, judge and compare them, render a
# laser spot and measure it, print a board, and the one-line errors of bad
# input. Arguments: the omma binary and the
# configs folder.
set -euo pipefail
omma="$1"
configs="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Inputs are never modified: the sha256 of every input file, taken once
# and compared after each stage.
hashes() { find "$@" -type f -print0 | sort -z | xargs -0 -r sha256sum; }

"$omma" simulate --config "$configs/small.json" --out "$work/d" \
  --render --render-limit 1 >"$work/sim.txt" 2>"$work/sim.err"
grep -Eq "eyes +19" "$work/sim.txt" || fail "simulate summary: $(cat "$work/sim.txt")"
grep -q "image 1/1 rendered" "$work/sim.err" || fail "no render progress: $(cat "$work/sim.err")"
for f in exposure_0000.png flat_field.png corners_truth.csv corners_decodable.csv; do
  [ -s "$work/d/images/$f" ] || fail "simulate --render: images/$f missing"
done
head -1 "$work/d/images/corners_truth.csv" | grep -qx "exposure,eye,grid_row,grid_col,x_px,y_px" \
  || fail "corners_truth.csv header"
inputs="$(hashes "$configs" "$work/d")"
check_inputs() { [ "$(hashes "$configs" "$work/d")" = "$inputs" ] || fail "an input changed ($1)"; }

# A print-ready board: PDF and PNG with the board JSON beside them.
"$omma" board --out "$work/board.pdf" --rows 4 --cols 6 >/dev/null
head -c 5 "$work/board.pdf" | grep -q "%PDF-" || fail "board.pdf is not a PDF"
grep -q '"rows": 4' "$work/board.json" || fail "board.json: $(cat "$work/board.json")"
"$omma" board --out "$work/board.png" --rows 4 --cols 6 --dpi 50 >/dev/null
[ -s "$work/board.png" ] || fail "board.png missing"

# Flag names with dashes work as well as gflags' underscores.
"$omma" calibrate --dataset "$work/d" --method zhang-pairs --out "$work/zp.json" \
  --min-common-corners=20 --allow-missing >"$work/zp.txt" 2>/dev/null
grep -Eq "pairs calibrated +42 / 42" "$work/zp.txt" || fail "zhang-pairs: $(cat "$work/zp.txt")"
"$omma" calibrate --dataset "$work/d" --out "$work/g.json" >"$work/g.txt" 2>/dev/null
grep -Eq "eyes calibrated +19 / 19" "$work/g.txt" || fail "global: $(cat "$work/g.txt")"
check_inputs calibrate

# The far field: the shipped scene 5 km away through the true unit, its
# tracks solved beside the corners.
"$omma" render-scene --truth "$work/d/truth.json" \
  --scene "$configs/../scenes/extra/far-field.json" --out "$work/sky.png" >/dev/null
"$omma" calibrate --dataset "$work/d" --far_field "$work/sky.png" \
  --far_field_flat "$work/sky.flat.png" --far_field_start "$work/g.json" \
  --out "$work/gf.json" >"$work/gf.txt" 2>"$work/gf.err"
grep -Eq "far field: [0-9]+ tracks" "$work/gf.err" || fail "far-field progress: $(cat "$work/gf.err")"
/usr/bin/python3 - "$work/gf.json" <<'PY' || fail "far-field summary"
import json, sys
f = json.load(open(sys.argv[1]))["solver"]["summary"]["far_field"]
assert f["tracks_used"] > 1000 and f["source"]["image"].endswith("sky.png"), f
PY
for bad in "--method=zhang-pairs --far_field=$work/sky.png:--far_field does not apply" \
           "--far_field_flat=$work/sky.flat.png:--far_field_flat needs --far_field" \
           "--far_field_start=$work/g.json:--far_field_start needs --far_field" \
           "--far_field=$work/board.png:board.png"; do
  args="${bad%%:*}"
  expected="${bad#*:}"
  # shellcheck disable=SC2086
  if "$omma" calibrate --dataset "$work/d" --out "$work/bad-far.json" $args 2>"$work/err.txt"; then
    fail "calibrate $args was accepted"
  fi
  grep -q -- "$expected" "$work/err.txt" || fail "calibrate $args: $(cat "$work/err.txt")"
  [ ! -e "$work/bad-far.json" ] || fail "a failed calibrate left output"
done
check_inputs "far field"

"$omma" eval calib --truth "$work/d/truth.json" --calib "$work/g.json" \
  --out "$work/report.json" >/dev/null
"$omma" eval compare --truth "$work/d/truth.json" \
  --calib "$work/zp.json,$work/g.json" --out "$work/compare.json" >/dev/null
[ -s "$work/report.json" ] && [ -s "$work/compare.json" ] || fail "eval outputs missing"
check_inputs eval

"$omma" render-spot --truth "$work/d/truth.json" --eye 19 --distance_mm 2000 \
  --out "$work/spot.png" >/dev/null
"$omma" measure --calib "$work/g.json" --image "$work/spot.png" \
  --out "$work/measure.json" >/dev/null
/usr/bin/python3 - "$work/measure.json" <<'PY' || fail "measured distance"
import json, sys
m = json.load(open(sys.argv[1]))
d = m["point"]["distance_mm"]
assert abs(d / 2000.0 - 1) < 0.03, d  # calibration-limited, a few per cent
assert len(m["point"]["eyes"]) >= 3, m["point"]["eyes"]
PY
check_inputs "render-spot, measure"

# Bad input: one line naming the key or the path, non-zero exit, no output.
/usr/bin/python3 - "$configs/small.json" "$work/bad.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["observations"]["noise_px"] = -1
json.dump(c, open(sys.argv[2], "w"))
PY
if "$omma" simulate --config "$work/bad.json" --out "$work/bad" 2>"$work/err.txt"; then
  fail "a negative noise was accepted"
fi
grep -q "observations.noise_px" "$work/err.txt" || fail "error text: $(cat "$work/err.txt")"
[ "$(wc -l <"$work/err.txt")" -eq 1 ] || fail "error is not one line"
[ ! -e "$work/bad" ] || fail "a failed simulate left output"
if "$omma" calibrate --dataset "$work/nothing" --out "$work/x.json" 2>"$work/err.txt"; then
  fail "a missing dataset was accepted"
fi
grep -q "nothing/manifest.json" "$work/err.txt" || fail "error text: $(cat "$work/err.txt")"
for bad in "--rows=0:--rows" "--pitch-mm=-1:--pitch_mm" \
           "--rows=40 --cols=40:692" "--out=$work/bad.eps:expected a file name ending in .pdf or .svg or .png"; do
  args="${bad%%:*}"
  expected="${bad#*:}"
  out_flag=(--out "$work/bad.pdf")
  [[ "$args" == --out=* ]] && out_flag=()
  # shellcheck disable=SC2086
  if "$omma" board "${out_flag[@]}" $args 2>"$work/err.txt"; then
    fail "omma board $args was accepted"
  fi
  grep -q -- "$expected" "$work/err.txt" || fail "board $args: $(cat "$work/err.txt")"
  [ "$(wc -l <"$work/err.txt")" -eq 1 ] || fail "board error is not one line"
  [ ! -e "$work/bad.pdf" ] && [ ! -e "$work/bad.eps" ] || fail "a failed board left output"
done
check_inputs "bad input"
echo "pipeline: all checks passed"
