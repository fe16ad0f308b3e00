#!/usr/bin/env bash
# Opens the report of cli.inspect in headless Chromium: every image must
# load (the page's own script lists broken ones on <body>), the page must
# name every eye, and a screenshot is kept beside the report.
# Usage: inspect_browser_test.sh REPORT_DIR EYES
# Exit 77 (ctest SKIP) where chromium is absent.
set -euo pipefail
report=$1
eyes=$2
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "chromium not installed (scripts/setup installs it): skipping"
  exit 77
fi
test -f "$report/index.html"
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
flags=(--headless --no-sandbox --disable-gpu --disable-background-networking
       --disable-component-update --disable-sync --no-first-run
       --user-data-dir="$profile" --virtual-time-budget=20000)
"$browser" "${flags[@]}" --dump-dom "file://$report/index.html" \
  > "$report/dom.html" 2> "$profile/stderr.txt" || {
  cat "$profile/stderr.txt"; exit 1; }
images=$(grep -o 'data-images="[0-9]*"' "$report/dom.html" | grep -o '[0-9]*' || true)
broken=$(grep -o 'data-broken-images="[^"]*"' "$report/dom.html" || true)
if [ -z "$images" ]; then
  echo "the page's load script did not run"; exit 1
fi
if [ "$broken" != 'data-broken-images="none"' ]; then
  echo "broken images: $broken"; exit 1
fi
for id in $(seq 1 "$eyes"); do
  grep -q "id=\"eye-$id\"" "$report/dom.html" || { echo "eye $id not named"; exit 1; }
done
"$browser" "${flags[@]}" --window-size=1200,3000 \
  --screenshot="$report/screenshot.png" "file://$report/index.html" \
  2> "$profile/stderr.txt" || { cat "$profile/stderr.txt"; exit 1; }
test -s "$report/screenshot.png"
echo "cli.inspect_browser: $images images loaded, $eyes eyes named, screenshot $report/screenshot.png"
