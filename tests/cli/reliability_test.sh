#!/usr/bin/env bash
# Every reproducer of the reliability trial (docs/reliability.md): bad
# input gives exit 1 and one error line (no signal, stack trace, hang or
# library text), or a correct result; no command ever changes an input
# (sha256 of every input file before and after each command).
# Arguments: the omma binary and the configs folder.
set -euo pipefail
omma="$1"
configs="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
in="$work/in"    # inputs: hashed before and after every command
out="$work/out"  # outputs of the commands that may write
mkdir -p "$in" "$out"

snapshot() { (cd "$in" && find . -type f -print0 | sort -z | xargs -0 -r sha256sum); }

# run EXPECTED_STATUS LABEL omma-args...: runs omma with a time limit,
# checks the status, that no signal, abort, stack trace or library text
# appeared, that a failure says so in exactly one "omma CMD: error:" line
# (the last; lines before it are progress or the list of what cannot be
# calibrated), and that no input changed.
run() {
  local expected="$1" label="$2"
  shift 2
  local before status=0
  before="$(snapshot)"
  timeout 60 "$omma" "$@" >"$work/stdout" 2>"$work/stderr" || status=$?
  [ "$status" != 124 ] || fail "$label: hung (killed after 60 s)"
  [ "$status" -lt 128 ] || fail "$label: killed by signal $((status - 128))"
  if grep -Eq "Check failed|terminate called|stack trace|Segmentation|Aborted|\[json\.exception|OpenCV\(|libpng|^[EWF][0-9]{8} " \
      "$work/stderr" "$work/stdout"; then
    fail "$label: library or crash text: $(cat "$work/stderr")"
  fi
  [ "$status" = "$expected" ] || fail "$label: exit $status, expected $expected: $(tail -3 "$work/stderr")"
  if [ "$expected" = 1 ]; then
    [ "$(grep -c ': error: ' "$work/stderr")" = 1 ] || fail "$label: not one error line: $(cat "$work/stderr")"
    tail -1 "$work/stderr" | grep -Eq '^omma [a-z-]+: error: ' || fail "$label: error not last: $(cat "$work/stderr")"
    if grep -v -E '^\[ *[0-9.]+ s\] |^  (eye|pair) [0-9]|^skipped: ' "$work/stderr" | grep -vq ': error: '; then
      fail "$label: stray lines: $(cat "$work/stderr")"
    fi
  fi
  [ "$before" = "$(snapshot)" ] || fail "$label: an input changed"
}
# expect_error LABEL PATTERN omma-args...: exit 1 and the error names PATTERN.
expect_error() {
  local label="$1" pattern="$2"
  shift 2
  run 1 "$label" "$@"
  grep -q -- "$pattern" "$work/stderr" || fail "$label: error does not name \"$pattern\": $(cat "$work/stderr")"
}
py() { /usr/bin/python3 - "$@"; }

# --- Inputs -----------------------------------------------------------------
cp "$configs/small.json" "$in/small.json"
"$omma" simulate --config "$in/small.json" --out "$in/d" --render --render-limit 1 >/dev/null 2>&1
"$omma" calibrate --dataset "$in/d" --out "$in/g.json" >/dev/null 2>&1
"$omma" render-spot --truth "$in/d/truth.json" --distance_mm 2000 --out "$in/spot.png" >/dev/null
mkdir "$in/photos" && echo "not omma's" >"$in/photos/keep.txt"
# derive SRC DST ROWS [huge|onepixel|dup|nocentre]: a copy of dataset SRC
# with the first ROWS observation rows (-1: all), mutated, and the
# manifest's count to match.
derive() {
  py "$@" <<'PY'
import json, os, shutil, sys
src, dst, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
mutation = sys.argv[4] if len(sys.argv) > 4 else ""
shutil.copytree(src, dst)
lines = open(os.path.join(src, "observations.csv")).read().splitlines()
rows = lines[1:] if n < 0 else lines[1:1 + n]
def with_pixel(r, x, y):
    return ",".join(r.split(",")[:4] + [x, y])
if mutation == "huge":  # 2 % of the coordinates at 1e300
    rows = [with_pixel(r, "1e300", "1e300") if i % 50 == 0 else r for i, r in enumerate(rows)]
if mutation == "onepixel":
    rows = [with_pixel(r, "100", "100") for r in rows]
if mutation == "dup":
    rows = rows + rows[:10]
if mutation == "nocentre":
    centre = json.load(open(os.path.join(src, "manifest.json")))["eyes"]
    rows = [r for r in rows if int(r.split(",")[1]) != centre]
open(os.path.join(dst, "observations.csv"), "w").write("\n".join([lines[0]] + rows) + "\n")
m = json.load(open(os.path.join(dst, "manifest.json")))
m["observations"] = len(rows)
json.dump(m, open(os.path.join(dst, "manifest.json"), "w"))
PY
}
for n in 0 10 50 3000; do derive "$in/d" "$in/d$n" "$n"; done
derive "$in/d" "$in/dhuge" -1 huge
derive "$in/d" "$in/done" -1 onepixel
derive "$in/d" "$in/ddup" -1 dup
derive "$in/d" "$in/dnocentre" -1 nocentre
# edit FILE PYTHON: FILE's JSON as j, changed by PYTHON, written to stdout.
edit() {
  py "$1" "$2" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
exec(sys.argv[2])
print(json.dumps(j))
PY
}
cp -r "$in/d" "$in/dboard"
edit "$in/d/board.json" 'j["first_code"] = 2147483000' >"$in/dboard/board.json"
cp -r "$in/d" "$in/dlayout"
edit "$in/d/board.json" 'j["layout"] = "caltag-2"' >"$in/dlayout/board.json"
edit "$in/d/truth.json" 'j["unit"]["eyes"][0]["sub_image"]["radius_px"] = 2147483647' >"$in/bigradius.json"
edit "$in/small.json" 'j["shell"]["ringz"] = 3' >"$in/typo.json"
edit "$in/small.json" 'j["observations"]["wrong_id_fraction"] = 0.02' >"$in/wrongid.json"
sed 's/"radius_mm": [0-9.]*/"radius_mm": 1e400/' "$in/small.json" >"$in/overflow.json"
grep -q 1e400 "$in/overflow.json" || fail "overflow.json not made"
cp -r "$in/d" "$in/dnotruth" && rm "$in/dnotruth/truth.json"
cp -r "$in/d" "$in/dunreadable"
for f in "$in/dunreadable"/images/exposure_*.png; do printf 'not an image' >"$f"; done
printf 'point,eye,x_px,y_px,sigma_px\n1,19,100,100,-0.5\n1,1,120,100,0.1\n' >"$in/negsigma.csv"
printf 'point,eye,x_px,y_px\n1,19,100,100\n1,1,120,100\n1,19,101,100\n' >"$in/dupeye.csv"
head -1 "$in/d/observations.csv" >"$in/dfrac.csv"
cp -r "$in/d" "$in/dfrac"
{ head -1 "$in/d/observations.csv"; echo "0,1.5,0,12,67.2,300.9"; } >"$in/dfrac/observations.csv"
edit "$in/dfrac/manifest.json" 'j["observations"] = 1' >"$in/dfrac.json" && mv "$in/dfrac.json" "$in/dfrac/manifest.json"
d="$in/d"

# --- Crashes ------------------------------------------------------------------
for n in 0 10 50; do
  expect_error "calibrate $n rows" "be calibrated" calibrate --dataset "$in/d$n" --out "$out/c.json"
done
for n in 0 10; do
  expect_error "calibrate $n rows, allow missing" "no eye can be calibrated" \
    calibrate --dataset "$in/d$n" --out "$out/c.json" --allow_missing
  expect_error "no-shell-prior $n rows" "no eye can be calibrated" \
    calibrate --dataset "$in/d$n" --variant no-shell-prior --out "$out/c.json" --allow_missing
done
expect_error "no-shell-prior without the centre eye" "centre eye 19" \
  calibrate --dataset "$in/dnocentre" --variant no-shell-prior --out "$out/c.json" --allow_missing
expect_error "1e300 coordinates" "observations.csv: line 2: column x_px" \
  calibrate --dataset "$in/dhuge" --out "$out/c.json"
expect_error "zhang-pairs, 1e300 coordinates" "column x_px" \
  calibrate --dataset "$in/dhuge" --method zhang-pairs --out "$out/c.json"
expect_error "board code overflow" "first_code" board --out "$out/b.pdf" --first_code 2147483000 --rows 100 --cols 100
for cmd in info calibrate; do
  expect_error "$cmd: board.json overflow" "board.json: rows, cols, first_code" \
    $cmd --dataset "$in/dboard" $([ $cmd = calibrate ] && echo --out "$out/c.json")
done
expect_error "detect: board.json overflow" "board.json" detect --dataset "$in/dboard" --out "$out/det"

# --- Hangs --------------------------------------------------------------------
expect_error "eval calib, radius 2^31-1" "sub_image.radius_px" \
  eval calib --truth "$in/bigradius.json" --calib "$in/g.json"
for bad in "--step_m=1e-9:distances" "--repeats=2000000000:--repeats" "--last_m=100000:--last_m"; do
  expect_error "eval distance $bad" "${bad#*:}" eval distance --dataset "$d" --calib "$in/g.json" \
    --out "$out/dist" "${bad%%:*}"
  [ ! -e "$out/dist" ] || fail "eval distance $bad left $out/dist"
done

# --- Inputs are never destroyed -------------------------------------------------
expect_error "simulate over a foreign folder" "not written by omma" \
  simulate --config "$in/small.json" --out "$in/photos"
expect_error "simulate over an earlier output" "--force" simulate --config "$in/small.json" --out "$d"
mkdir "$in/cfg" && cp "$in/small.json" "$in/cfg/" && : >"$in/cfg/.omma-output"
expect_error "simulate --force over the folder of its config" "holds the input" \
  simulate --config "$in/cfg/small.json" --out "$in/cfg" --force
expect_error "detect --out its dataset" "is an input" detect --dataset "$d" --out "$d" --force
expect_error "calibrate over observations.csv" "is an input" calibrate --dataset "$d" --out "$d/observations.csv"
expect_error "calibrate --out the dataset folder's parent" "holds the input" calibrate --dataset "$d" --out "$in"
expect_error "eval calib --out = --calib" "is an input" \
  eval calib --truth "$d/truth.json" --calib "$in/g.json" --out "$in/g.json"
expect_error "eval calib --out = --truth" "is an input" \
  eval calib --truth "$d/truth.json" --calib "$in/g.json" --out "$d/truth.json"
expect_error "eval compare --out = a calibration" "is an input" \
  eval compare --truth "$d/truth.json" --calib "$in/g.json" --out "$in/g.json"
expect_error "render-spot --out = --truth" "is an input" render-spot --truth "$d/truth.json" --out "$d/truth.json"
expect_error "measure --out = --image" "is an input" measure --calib "$in/g.json" --image "$in/spot.png" --out "$in/spot.png"
expect_error "measure --out = another command's file" "exists and holds an omma.truth file" \
  measure --calib "$in/g.json" --image "$in/spot.png" --out "$d/truth.json"
cp "$d/truth.json" "$out/a-truth.json"
expect_error "calibrate --out = another command's file" "exists and holds an omma.truth file" \
  calibrate --dataset "$d" --out "$out/a-truth.json"
! grep -q "solving" "$work/stderr" || fail "the output's kind is checked only after the solve"
expect_error "detect --out = --image" "is an input" \
  detect --image "$d/images/exposure_0000.png" --board-rows 4 --board-cols 6 --out "$d/images/exposure_0000.png"
expect_error "eval distance --out holding an input" "holds the input" \
  eval distance --dataset "$d" --calib "$in/g.json" --out "$in" --force
run 0 "simulate --force over an earlier output" simulate --config "$in/small.json" --out "$out/s"
run 0 "simulate --force over an earlier output" simulate --config "$in/small.json" --out "$out/s" --force
[ -f "$out/s/.omma-output" ] || fail "no marker in $out/s"

# --- Nothing left behind ----------------------------------------------------------
expect_error "board --board_json into a missing folder" "nodir" \
  board --out "$out/b.pdf" --board_json "$out/nodir/b.json"
[ ! -e "$out/b.pdf" ] || fail "a failed board left b.pdf"
expect_error "eval distance argument error" "--eyes" \
  eval distance --dataset "$d" --calib "$in/g.json" --out "$out/dist2" --eyes 127
[ ! -e "$out/dist2" ] || fail "eval distance left an empty folder"
start=$(date +%s)
expect_error "calibrate --out into a missing folder" "does not exist" \
  calibrate --dataset "$d" --method zhang-pairs --out "$out/nodir/c.json"
[ $(($(date +%s) - start)) -le 5 ] || fail "the output path was checked after the solve"

# --- Nonsense with exit 0 -----------------------------------------------------------
expect_error "zhang-pairs, every corner at one pixel" "within half a pixel" \
  calibrate --dataset "$in/done" --method zhang-pairs --out "$out/c.json"
expect_error "global, every corner at one pixel" "within half a pixel" \
  calibrate --dataset "$in/done" --out "$out/c.json"
expect_error "board --pitch_mm inf" "--pitch_mm: expected a number in (0, 1000], got inf" \
  board --out "$out/b.pdf" --pitch_mm inf
for flag in "--distance_mm=inf" "--distance_mm=nan" "--offset_deg=nan" "--offset_deg=inf"; do
  expect_error "render-spot $flag" "${flag%%=*}" render-spot --truth "$d/truth.json" --out "$out/s.png" "$flag"
done
expect_error "negative sigma_px" "line 2: column sigma_px" \
  measure --calib "$in/g.json" --correspondences "$in/negsigma.csv"
for sigma in -1 nan; do
  expect_error "--centroid_sigma_px $sigma" "--centroid_sigma_px" \
    measure --calib "$in/g.json" --image "$in/spot.png" --centroid_sigma_px "$sigma"
done
expect_error "duplicate observation rows" "repeats line 2" calibrate --dataset "$in/ddup" --out "$out/c.json"
expect_error "duplicate correspondence eyes" "line 4: point 1: eye 19 repeats line 2" \
  measure --calib "$in/g.json" --correspondences "$in/dupeye.csv"
expect_error "config typo" "typo.json: shell.ringz: unknown key" simulate --config "$in/typo.json" --out "$out/t"
run 0 "wrong_id_fraction" simulate --config "$in/wrongid.json" --out "$out/w"
grep -Eq "[1-9][0-9]* wrong ids" "$work/stdout" || fail "no wrong ids: $(cat "$work/stdout")"
expect_error "board layout" "board.json: layout" info --dataset "$in/dlayout"
expect_error "--variant with zhang-pairs" "--variant does not apply" \
  calibrate --dataset "$d" --method zhang-pairs --variant no-shell-prior --out "$out/c.json"
expect_error "--min_markers with global" "--min_markers applies to global only" \
  calibrate --dataset "$d" --min_markers 40 --out "$out/c.json"
expect_error "--labels with eval calib" "--labels does not apply" \
  eval calib --truth "$d/truth.json" --calib "$in/g.json" --labels a
expect_error "negative threads" "--threads" calibrate --dataset "$d" --threads -1 --out "$out/c.json"
expect_error "detect: every image unreadable" "no image could be used" \
  detect --dataset "$in/dunreadable" --out "$out/det"
run 0 "info without its truth" info --dataset "$in/dnotruth"
grep -q "missing" "$work/stdout" || fail "info shows a missing truth as present: $(cat "$work/stdout")"
py "$in/d" "$out/other.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1] + "/manifest.json"))["config"]
c["shell"]["rings"] = 1
json.dump(c, open(sys.argv[2], "w"))
PY
"$omma" simulate --config "$out/other.json" --out "$out/other" >/dev/null 2>&1
"$omma" calibrate --dataset "$out/other" --out "$out/other-g.json" >/dev/null 2>&1
expect_error "eval distance with another unit's calibration" "does not match the truth" \
  eval distance --dataset "$d" --calib "$out/other-g.json" --out "$out/dist3"
expect_error "eval calib with another unit's calibration" "other-g.json: calibration does not match" \
  eval calib --truth "$d/truth.json" --calib "$out/other-g.json"

# --- Misleading results ---------------------------------------------------------------
run 0 "zhang-pairs without the centre eye" \
  calibrate --dataset "$in/dnocentre" --method zhang-pairs --allow_missing --out "$out/zp.json"
grep -q "chained from eye [0-9]* (the centre eye 19 could not be calibrated)" "$work/stdout" \
  || fail "summary: $(cat "$work/stdout")"
py "$out/zp.json" <<'PY' || fail "zhang-pairs rig without the centre eye"
import json, sys
c = json.load(open(sys.argv[1]))
s = c["solver"]["summary"]
root = s["rig_root_eye"]
assert root != 19 and 1 <= root <= 6, root  # an eye of the inner ring
assert "the centre eye 19 could not be calibrated" in s["rig"], s["rig"]
assert 19 in s["rig_unreached_eyes"], s["rig_unreached_eyes"]
PY
run 1 "coverage before the solve" calibrate --dataset "$in/d3000" --out "$out/c.json"
grep -q "found before solving" "$work/stderr" || fail "coverage: $(cat "$work/stderr")"
grep -Eq "^  eye [0-9]+: only" "$work/stderr" || fail "gaps by eye: $(cat "$work/stderr")"
grep -Eq "^  pair [0-9]+-[0-9]+: eye" "$work/stderr" || fail "gaps by pair: $(cat "$work/stderr")"

# --- Messages -------------------------------------------------------------------------
expect_error "JSON number overflow" "overflow.json: shell.radius_mm: number out of range" \
  simulate --config "$in/overflow.json" --out "$out/o"
expect_error "a folder as --image" "is a folder" measure --calib "$in/g.json" --image "$in/photos"
expect_error "a fractional eye" "line 2: column eye: expected a non-negative integer" info --dataset "$in/dfrac"
"$omma" board --out "$out/tiny.png" --rows 2 --cols 2 --dpi 20 >/dev/null
expect_error "measure: wrong-size image" "tiny.png: expected a" measure --calib "$in/g.json" --image "$out/tiny.png"
py "$out/tiny.png" "$in/huge.png" <<'PY'
import struct, sys, zlib
b = bytearray(open(sys.argv[1], "rb").read())
b[16:24] = struct.pack(">II", 200000, 200000)
b[29:33] = struct.pack(">I", zlib.crc32(bytes(b[12:29])) & 0xFFFFFFFF)
open(sys.argv[2], "wb").write(b)
PY
expect_error "a PNG header of 4e10 pixels" "huge.png: PNG of 200000 x 200000 px" \
  detect --image "$in/huge.png" --board-rows 2 --board-cols 2 --out "$out/x.csv"
head -c 2000 "$d/images/exposure_0000.png" >"$in/cut.png"
expect_error "a truncated PNG" "cut.png: truncated PNG" measure --calib "$in/g.json" --image "$in/cut.png"
"$omma" calibrate --help >"$work/help.txt"
grep -q 'default "0.2")' "$work/help.txt" || fail "help default: $(grep -A1 position_sigma "$work/help.txt")"
! grep -q '0000000' "$work/help.txt" || fail "float noise in help"
"$omma" eval calib --help >"$work/help.txt"
! grep -q "repeats" "$work/help.txt" || fail "eval calib --help shows eval distance"
"$omma" render-spot --help | grep -q "seed" || fail "render-spot --help"
! "$omma" render-spot --help | grep -q "keeps the seed of the config" || fail "seed help"
run 0 "render-spot default eye on a small unit" render-spot --truth "$d/truth.json" --out "$out/spot.png"
run 0 "eval distance default eyes on a small unit" eval distance --dataset "$d" --calib "$in/g.json" \
  --out "$out/dist4" --first_m 1 --last_m 1 --repeats 1
grep -q "^19 " "$work/stdout" || fail "default eyes: $(head -5 "$work/stdout")"
expect_error "--function_tolerance out of range" "--function_tolerance" \
  calibrate --dataset "$d" --function_tolerance 0.5 --out "$out/c.json"
# Malformed flags reach the user in omma's form, not gflags' own lines.
expect_error "a flag value that is not a number" '--function_tolerance: expected a number' \
  calibrate --dataset "$d" --function_tolerance x --out "$out/c.json"
expect_error "an int32 flag out of range" '--max_iterations: expected an integer from' \
  calibrate --dataset "$d" --max_iterations 99999999999 --out "$out/c.json"
expect_error "a bool flag with a bad value" '--covariance: expected true or false, got "maybe"' \
  calibrate --dataset "$d" --covariance=maybe --out "$out/c.json"
expect_error "an unknown flag" "unknown flag --ringz" simulate --config "$in/small.json" --ringz 3 --out "$out/s"
expect_error "a flag without its value" "--out needs a value" calibrate --dataset "$d" --out
run 0 "--noNAME sets a bool flag" calibrate --dataset "$d" --nocovariance --out "$out/nocov.json"
# --- The trial of 2026-12-21 (docs/reliability.md) ----------------------------------
# inspect --force over a folder that holds an input: the dataset itself, the
# folder of the calibration, a folder holding a file the manifest names.
"$omma" inspect --dataset "$d" --calib "$in/g.json" --cross_validation=false --out "$in/ins" >/dev/null 2>&1
cp "$in/g.json" "$in/ins/g.json"
"$omma" inspect --dataset "$d" --calib "$in/g.json" --cross_validation=false --out "$in/obs" >/dev/null 2>&1
cp "$d/observations.csv" "$in/obs/observations.csv"
cp -r "$d" "$in/dabs"
edit "$d/manifest.json" "j['files']['observations'] = '$in/obs/observations.csv'" >"$in/dabs/manifest.json"
rm "$in/dabs/observations.csv"
for force in "" "--force"; do
  expect_error "inspect --out the dataset $force" "is an input" \
    inspect --dataset "$d" --calib "$in/g.json" --out "$d" $force
  expect_error "inspect --out the calibration's folder $force" "holds the input $in/ins/g.json" \
    inspect --dataset "$d" --calib "$in/ins/g.json" --out "$in/ins" $force
  expect_error "inspect --out a folder with the observations $force" "holds the input $in/obs/observations.csv" \
    inspect --dataset "$in/dabs" --calib "$in/g.json" --out "$in/obs" $force
done
# --force replaces only an output of the same kind: never a dataset by a report.
cp -r "$d" "$out/dcopy"
expect_error "inspect --force over another dataset" "holds an omma dataset, not an omma inspection" \
  inspect --dataset "$d" --calib "$in/g.json" --out "$out/dcopy" --force
[ -f "$out/dcopy/manifest.json" ] || fail "inspect --force replaced a dataset"
run 0 "an absolute files.observations is read as written" info --dataset "$in/dabs"
# Covariances that are none.
edit "$in/g.json" 'c = j["eyes"][3]["sigma"]["covariance"]; c[1] = -c[1] * 1000 - 1' >"$in/asym.json"
expect_error "an asymmetric covariance" "asym.json: eyes\[3\].sigma.covariance: expected a symmetric covariance" \
  measure --calib "$in/asym.json" --image "$in/spot.png"
edit "$in/g.json" 'import math; c = j["eyes"][3]["sigma"]["covariance"]; n = j["eyes"][3]["sigma"]["covariance_shape"][0]; c[1] = c[n] = 2 * math.sqrt(c[0] * c[n + 1])' >"$in/indefinite.json"
expect_error "an indefinite covariance" "indefinite.json: eyes\[3\].sigma.covariance: expected a positive semi-definite" \
  measure --calib "$in/indefinite.json" --image "$in/spot.png"
# A config whose corners no later command accepts.
edit "$in/small.json" 'j["observations"]["noise_px"] = 1e9' >"$in/noisy.json"
expect_error "simulate, noise 1e9 px" "noisy.json: observations.noise_px: expected a number in \[0, 10\]" \
  simulate --config "$in/noisy.json" --out "$out/noisy"
# A file is what its name says.
for name in sp.jpg sp.txt sp; do
  expect_error "render-spot --out $name" "$name: expected a file name ending in .png" \
    render-spot --truth "$d/truth.json" --out "$out/$name"
  [ ! -e "$out/$name" ] || fail "render-spot wrote $name"
done
# The same command replaces its own output.
py "$in/g.json" "$in/spot.png" "$in/c.csv" "$omma" <<'PY'
import json, subprocess, sys
calib, spot, out, omma = sys.argv[1:]
r = subprocess.run([omma, "measure", "--calib", calib, "--image", spot, "--out", out + ".json"],
                   capture_output=True, text=True, check=True)
m = json.load(open(out + ".json"))
reference = m["point"]["reference_eye"]
spots = sorted(m["spots"], key=lambda s: s["eye"] != reference)
with open(out, "w") as f:
    f.write("point,eye,x_px,y_px,sigma_px\n")
    for s in spots:
        f.write("1,%d,%.6f,%.6f,0.01\n" % (s["eye"], s["upright_px"][0], s["upright_px"][1]))
PY
rm -f "$in/c.csv.json"
for time in first second; do
  run 0 "measure --correspondences, $time run" \
    measure --calib "$in/g.json" --correspondences "$in/c.csv" --out "$out/m.csv"
done
echo "notes" >"$out/notes.txt"
expect_error "measure --out over a text file" "notes.txt: exists and holds text" \
  measure --calib "$in/g.json" --correspondences "$in/c.csv" --out "$out/notes.txt"
# Under --allow_missing an eye needs its views, and a calibration its eyes.
expect_error "calibrate 50 rows, allow missing" "no eye can be calibrated: none has 3 views" \
  calibrate --dataset "$in/d50" --out "$out/c.json" --allow_missing
run 0 "calibrate 3000 rows, allow missing" calibrate --dataset "$in/d3000" --out "$out/c3000.json" --allow_missing
grep -Eq "^  eye [0-9]+: only [0-2] views of >= 12 corners" "$work/stderr" \
  || fail "eyes with too few views not named: $(cat "$work/stderr")"
edit "$in/g.json" 'for e in j["eyes"]: e["calibrated"] = False; e.pop("sigma", None)
j.pop("cross_covariances", None)' >"$in/noeyes.json"
expect_error "eval calib, no calibrated eye" "noeyes.json: eyes: expected at least one calibrated eye" \
  eval calib --truth "$d/truth.json" --calib "$in/noeyes.json"
# Eye 1 keeps its views of even exposures only, the others their odd ones:
# no exposure links eye 1 to the rest. With the shell prior its roll is
# free (named before solving); without it the rig is two groups.
cp -r "$d" "$in/apart"
py "$d/observations.csv" "$in/apart" <<'PY'
import json, sys
source, folder = sys.argv[1:]
lines = open(source).read().splitlines()
kept = [lines[0]] + [l for l in lines[1:]
                     if (int(l.split(",")[1]) == 1) == (int(l.split(",")[0]) % 2 == 0)]
open(folder + "/observations.csv", "w").write("\n".join(kept) + "\n")
manifest = json.load(open(folder + "/manifest.json"))
manifest["observations"] = len(kept) - 1
json.dump(manifest, open(folder + "/manifest.json", "w"), indent=2)
PY
expect_error "calibrate, an eye sharing no exposure" "eye 1: shares no exposure with another eye" \
  calibrate --dataset "$in/apart" --out "$out/apart.json"
run 0 "the same, allow missing" calibrate --dataset "$in/apart" --out "$out/apart.json" --allow_missing
expect_error "no-shell-prior, a rig in two groups" "2 groups: eyes 1; eyes 2-19" \
  calibrate --dataset "$in/apart" --out "$out/apart.json" --variant no-shell-prior
# Smaller messages.
expect_error "a flag given twice" "--out is given twice" \
  calibrate --dataset "$d" --out "$out/c.json" --out "$out/c2.json"
expect_error "a bool flag given twice" "--covariance is given twice" \
  calibrate --dataset "$d" --covariance --nocovariance --out "$out/c.json"
expect_error "--triangulation bogus" "--triangulation: expected binocular" \
  measure --calib "$in/g.json" --image "$in/spot.png" --triangulation bogus
expect_error "a double below the smallest normal" '--offset_deg: expected a number (0, or of magnitude 2.3e-308 to 1.7e308), got "1e-308"' \
  render-spot --truth "$d/truth.json" --out "$out/s.png" --offset_deg=1e-308
run 0 "the bound the message states" render-spot --truth "$d/truth.json" --out "$out/s.png" --offset_deg=2.3e-308
edit "$d/manifest.json" 'j["sensor"]["pixels_per_pitch"] = 10' >"$out/pitch.json"
cp -r "$d" "$out/dpitch" && cp "$out/pitch.json" "$out/dpitch/manifest.json"
expect_error "a sensor error" "manifest.json: sensor: pixels_per_pitch" info --dataset "$out/dpitch"
! grep -q "sensor: sensor:" "$work/stderr" || fail "the key twice: $(cat "$work/stderr")"
expect_error "the iteration limit" "did not converge after 1 iterations: the iteration limit (--max_iterations 1) was reached" \
  calibrate --dataset "$d" --max_iterations 1 --out "$out/c.json"
! grep -q "Number of iterations" "$work/stderr" || fail "the count twice: $(cat "$work/stderr")"
echo "reliability: all checks passed"
