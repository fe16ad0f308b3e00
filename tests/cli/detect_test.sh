#!/usr/bin/env bash
# omma detect end to end: the real CALTag photograph (all 45 corners, the
# reference's ids, close to its positions), a synthetic sub-image with its
# mask, and the one-line errors of bad input (nothing written, exit 1).
# Arguments: the omma binary, the shared data folder, the calib test data.
set -euo pipefail
omma="$1"
real="$2/caltag-real"
data="$3"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Inputs are never modified: the sha256 of every input file, taken once
# and compared after each stage.
hashes() { find "$@" -type f -print0 | sort -z | xargs -0 -r sha256sum; }
input_dirs=("$data")
if [ -d "$real" ]; then input_dirs+=("$real"); fi
inputs="$(hashes "${input_dirs[@]}")"
check_inputs() { [ "$(hashes "${input_dirs[@]}")" = "$inputs" ] || fail "an input changed ($1)"; }

# The real photograph lives beside the repository (../shared/data); a
# checkout without it skips this part and says so.
if [ -f "$real/test1.png" ]; then
  "$omma" detect --image "$real/test1.png" --board-rows 8 --board-cols 4 \
    --out "$work/corners.csv" >"$work/out.txt"
  grep -q "detected 45 corners in" "$work/out.txt" || fail "real photograph: $(cat "$work/out.txt")"
  [ "$(head -1 "$work/corners.csv")" = "grid_row,grid_col,x_px,y_px" ] || fail "CSV header"
  /usr/bin/python3 - "$work/corners.csv" "$real/test1_reference_corners.csv" <<'PY' || fail "corners vs reference"
import csv, math, sys
found = {(int(r["grid_row"]), int(r["grid_col"])): (float(r["x_px"]), float(r["y_px"]))
         for r in csv.DictReader(open(sys.argv[1]))}
ref = {(int(r["grid_row"]), int(r["grid_col"])): (float(r["x_px"]), float(r["y_px"]))
       for r in csv.DictReader(open(sys.argv[2]))}
assert set(found) == set(ref), sorted(set(found) ^ set(ref))
rms = math.sqrt(sum((found[k][0] - x) ** 2 + (found[k][1] - y) ** 2
                    for k, (x, y) in ref.items()) / len(ref))
assert rms <= 0.1, rms
PY
else
  echo "SKIP real photograph: $real/test1.png not found"
fi

"$omma" detect --image "$data/caltag_subimage_tilted.png" \
  --mask "$data/caltag_subimage_mask.png" --board-rows 15 --board-cols 22 \
  --repeat 3 --out "$work/sub.csv" >"$work/out.txt"
grep -Eq "detected [0-9]{3} corners in .*median of 3 runs" "$work/out.txt" || fail "sub-image: $(cat "$work/out.txt")"

# Bad input: one line naming the file, exit code 1, nothing written.
: >"$work/empty.png"
head -c 20000 "$data/caltag_subimage_tilted.png" >"$work/truncated.png"
printf 'not an image at all' >"$work/corrupt.png"
for bad in "$work/missing.png" "$work/empty.png" "$work/truncated.png" "$work/corrupt.png"; do
  status=0
  "$omma" detect --image "$bad" --board-rows 8 --board-cols 4 \
    --out "$work/bad.csv" >/dev/null 2>"$work/err.txt" || status=$?
  [ "$status" = 1 ] || fail "$bad: exit code $status"
  grep "omma detect: error" "$work/err.txt" | grep -q "$bad" || fail "$bad: $(cat "$work/err.txt")"
  [ ! -e "$work/bad.csv" ] || fail "$bad: output written"
done
# An image of another size than the mask: a small printed board.
"$omma" board --out "$work/other.png" --rows 2 --cols 2 --dpi 20 \
  --board-json "$work/other.json" >/dev/null
status=0
"$omma" detect --image "$work/other.png" --mask "$data/caltag_subimage_mask.png" \
  --board-rows 8 --board-cols 4 --out "$work/bad.csv" >/dev/null 2>"$work/err.txt" || status=$?
[ "$status" = 1 ] && grep -q "caltag_subimage_mask.png: mask of 380 x 380" "$work/err.txt" || fail "mask size: $(cat "$work/err.txt")"
status=0
"$omma" detect --image "$work/other.png" --out "$work/bad.csv" >/dev/null 2>"$work/err.txt" || status=$?
[ "$status" = 1 ] && grep -q "board_rows" "$work/err.txt" || fail "missing board size: $(cat "$work/err.txt")"
[ ! -e "$work/bad.csv" ] || fail "output written after an error"
check_inputs detect
echo "detect: all checks passed"
