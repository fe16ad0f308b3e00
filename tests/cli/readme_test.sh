#!/usr/bin/env bash
# Every command block of the README (between "readme-commands" markers)
# runs as written, in order, from the top of a copy of the source tree
# with the built program in place: a README example that refers to a file
# no earlier line makes fails here.
# Arguments: the source folder and the omma binary.
set -euo pipefail
source_dir="$1"
omma="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

mkdir -p "$work/tree/build/cli"
cp -r "$source_dir/datasets-synthetic" "$work/tree/"
cp "$omma" "$work/tree/build/cli/omma"
/usr/bin/python3 - "$source_dir/README.md" >"$work/commands.sh" <<'PY'
import sys
lines, inside = [], False
for line in open(sys.argv[1]):
    if "readme-commands: begin" in line:
        inside = True
    elif "readme-commands: end" in line:
        inside = False
    elif inside and line.startswith("    "):
        lines.append(line[4:].rstrip("\n"))
if not lines:
    sys.exit("no readme-commands blocks in the README")
print("set -euo pipefail")
for line in lines:
    if line.strip() and not line.lstrip().startswith("#"):
        print('echo "+ %s"' % line.replace('"', '\\"').replace("$", "\\$"))
    print(line)
PY
(cd "$work/tree" && bash "$work/commands.sh") >"$work/log" 2>&1 \
  || { tail -30 "$work/log"; fail "a README command failed (above)"; }
grep -c '^+ ' "$work/log" | xargs echo "README commands run:"
echo "readme: OK"
