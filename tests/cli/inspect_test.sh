#!/usr/bin/env bash
# omma inspect end to end on the small config: simulate, calibrate, inspect
# (no truth read: the truth file is moved away first), then check the report.
# Usage: inspect_test.sh OMMA CONFIG_DIR REPORT_DIR
set -euo pipefail
omma=$1
configs=$2
report=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$omma" simulate --config "$configs/small.json" --out "$work/ds" >/dev/null
"$omma" calibrate --dataset "$work/ds" --out "$work/g.json" >/dev/null
# Inspect must not need the truth: take it away (and out of the manifest).
rm "$work/ds/truth.json"
python3 - "$work/ds/manifest.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
m["truth_file"] = ""
json.dump(m, open(sys.argv[1], "w"), indent=2)
PY
rm -rf "$report"
"$omma" inspect --dataset "$work/ds" --calib "$work/g.json" --out "$report" \
  > "$work/inspect.txt"
cat "$work/inspect.txt"

python3 - "$report" <<'PY'
import json, os, sys
report = sys.argv[1]
j = json.load(open(os.path.join(report, "inspect.json")))
assert j["format"] == "omma.inspection", j["format"]
eyes = j["eyes"]
assert len(eyes) == 19, len(eyes)
for e in eyes:
    for key in ("eye", "verdict", "reasons", "exposures_used", "corners_used",
                "residual_rms_px", "outliers", "coverage", "predicted_sigma",
                "projection_uncertainty", "predicted_error"):
        assert key in e, (e["eye"], key)
    assert e["verdict"] in ("ok", "few-exposures", "poor-coverage",
                            "high-residual", "cross-validation"), e["verdict"]
    for f in e["figures"].values():
        assert os.path.getsize(os.path.join(report, f)) > 0, f
ok = sum(e["verdict"] == "ok" for e in eyes)
assert ok == 19, "healthy small unit: %d of 19 ok" % ok
sp = j["shell_prior"]
for key in ("stated_position_sigma_mm", "estimated_position_sigma_mm",
            "stated_axis_sigma_deg", "estimated_axis_sigma_deg"):
    assert sp[key] > 0, key
assert j["cross_validation"]["run"], j["cross_validation"]["note"]
print("inspect.json: 19 eyes ok, shell prior %.3f mm / %.3f deg estimated"
      % (sp["estimated_position_sigma_mm"], sp["estimated_axis_sigma_deg"]))
PY

# Bad input: a calibration that is not there is named.
if "$omma" inspect --dataset "$work/ds" --calib "$work/missing.json" \
     --out "$work/r2" 2> "$work/err.txt"; then
  echo "inspect with a missing calibration succeeded"; exit 1
fi
grep -q "missing.json" "$work/err.txt"
test ! -e "$work/r2"
# A second run into the same report folder needs --force, and keeps the
# first report when it is not given.
if "$omma" inspect --dataset "$work/ds" --calib "$work/g.json" --out "$report" \
     --cross_validation=false 2> "$work/err.txt"; then
  echo "inspect replaced its report without --force"; exit 1
fi
grep -q -- "--force" "$work/err.txt"
test -s "$report/inspect.json"
"$omma" inspect --dataset "$work/ds" --calib "$work/g.json" --out "$report" \
  --cross_validation=false --force >/dev/null
test -s "$report/index.html"
echo "cli.inspect passed"
