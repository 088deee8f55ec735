#!/usr/bin/env bash
# Compares two folders written by tools/identity/run_decks.sh: plotfiles, logs' exit
# codes and resolved decks byte for byte, checkpoints with h5diff (hdf5-tools),
# run_summary.json without its timings. Exit status 0 when everything is identical.
#   bash tools/identity/compare_runs.sh /tmp/before /tmp/after
A=$1; B=$2; status=0
for d in "$A"/*/; do
  n=$(basename "$d")
  [ -d "$B/$n" ] || { echo "$n: missing in $B"; status=1; continue; }
  if ! diff -r -q -x run_summary.json -x 'chk*.h5' "$A/$n" "$B/$n"; then status=1; fi
  for c in "$A/$n"/chk*.h5; do
    [ -e "$c" ] || continue
    out=$(h5diff -r "$c" "$B/$n/$(basename "$c")" 2>&1); rc=$?
    [ $rc -eq 0 ] || { echo "$n/$(basename "$c"): h5diff rc $rc"; echo "$out" | head -20; status=1; }
  done
  if [ -f "$A/$n/run_summary.json" ]; then
    python3 - "$A/$n/run_summary.json" "$B/$n/run_summary.json" <<'PY' || status=1
import json, sys
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if not any(t in k for t in ("seconds", "fraction", "per_second"))}
    if isinstance(x, list):
        return [strip(v) for v in x]
    if isinstance(x, str):
        return x.split("/")[-1]  # plotfile paths name the output folder
    return x
a, b = (strip(json.load(open(p))) for p in sys.argv[1:])
if a != b:
    print(sys.argv[1], "summary differs"); sys.exit(1)
PY
  fi
done
for f in "$A"/exits.txt "$A"/*.err; do
  cmp -s "$f" "$B/$(basename "$f")" || { echo "$(basename "$f") differs"; status=1; }
done
echo "compare status $status"
exit $status
