#!/usr/bin/env bash
# Fails when a shell script under pipefail pipes a command into a reader that
# stops early (grep -q, -l or -m, head): the writer then dies of SIGPIPE at
# random, and the pipeline fails though the reader found its line, or passes
# though it found the line that should fail it. Such a check reads the whole
# output first: grep -q PATTERN <<<"$(command)". A pipeline continued on the
# next line (a line ending in one |) is read as one line.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts=$(git ls-files '*.sh' .ci/run 2>/dev/null || find . -name '*.sh' -not -path './build*')
found=0
for script in $scripts; do
  grep -q 'pipefail' "$script" || continue
  if awk -v script="$script" '
      { line = held == "" ? $0 : held " " $0; at = held == "" ? NR : at }
      /[^|]\|[[:space:]]*$/ { held = line; next }
      { held = "" }
      line ~ /[^|]\|[[:space:]]*(grep[[:space:]]+-[[:alnum:]]*[qlm]|head)([[:space:]]|$)/ {
        print script ":" at ": " line; bad = 1
      }
      END { exit bad ? 0 : 1 }' "$script"; then
    found=1
  fi
done
[ "$found" = 0 ] || { echo "FAIL: a pipeline above stops reading early under pipefail" >&2; exit 1; }
echo "ok: no pipeline under pipefail stops reading early"
