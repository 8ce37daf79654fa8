#!/bin/bash
# demo_test.sh <run-in-own-network> <scripts/demo> <bin dir> <work dir>: `make demo`'s script, at
# a 320x256 sensor to keep it quick, in a network namespace of its own (so its gridscan-simcam
# meets no other GigE Vision device). It must exit 0 (both processes stopped cleanly), write a
# .gsp and a .ply per view, and its summary must hold 8 views whose depth agrees with the
# simulator's truth: RMS under 100 um (a run gave 40 to 44), at most 15% of the truth's valid pixels
# missed (a run missed up to 9.7%, on the views that face the projector at a grazing angle), at
# most 0.5% of the points where the truth has no surface, and the points adding up. Then its
# merged mesh: written, fewer vertices than the views' points (the overlaps went), and its vertices
# within the same 100 um RMS of the truth surface (they are the views' points, averaged where
# several views measured them; a run gave 24 um).
set -euo pipefail
wrapper=$1 demo=$2 bin=$3 work=$4
rm -rf "$work"
mkdir -p "$work"
status=0
"$wrapper" "$demo" --sensor 320x256 --bin "$bin" --out "$work/out" > "$work/summary.txt" \
  2> "$work/stderr.txt" || status=$?
cat "$work/summary.txt"
if [ "$status" -ne 0 ]; then
  echo "demo_test: scripts/demo exited $status:" >&2
  cat "$work/stderr.txt" >&2
  exit 1
fi
fail() { echo "demo_test: $*" >&2; exit 1; }
grep -q "^  views        8 stored, " "$work/summary.txt" || fail "the summary does not say 8 views"
[ "$(ls "$work/out"/patch-*.gsp | wc -l)" -eq 8 ] || fail "not 8 .gsp files in $work/out"
[ "$(ls "$work/out"/patch-*.ply | wc -l)" -eq 8 ] || fail "not 8 .ply files in $work/out"
# The truth table's rows: view, points, e, truth e, missed, RMS, p99, max, wrong.
awk -v total="$(sed -n 's/^  views        8 stored, \([0-9]*\) points in all.*/\1/p' \
    "$work/summary.txt")" '
  $1 ~ /^[0-7]$/ && NF == 9 {
    rows++; seen[$1] = 1; sum += $2
    if ($2 <= 0) { print "view " $1 ": no points"; bad = 1 }
    if ($6 >= 100) { print "view " $1 ": RMS " $6 " um is not under 100 um"; bad = 1 }
    if ($5 > 0.15 * ($2 + $5 - $9)) { print "view " $1 ": missed " $5 " truth pixels"; bad = 1 }
    if ($9 > 0.005 * $2) { print "view " $1 ": " $9 " points where the truth has none"; bad = 1 }
  }
  END {
    if (rows != 8 || length(seen) != 8) { print "the truth table has " rows " rows, not views 0..7"; bad = 1 }
    if (sum != total) { print "the views add up to " sum " points, the summary says " total; bad = 1 }
    exit bad
  }' "$work/summary.txt" >&2 || fail "the summary disagrees with the truth"
[ -s "$work/out/merged.ply" ] || fail "no merged mesh $work/out/merged.ply"
grep -Eq "^    align        [0-7] of 7 consecutive pairs converged" "$work/summary.txt" ||
  fail "the summary does not say how the 7 pairs aligned"
awk -v total="$(sed -n 's/^  views        8 stored, \([0-9]*\) points in all.*/\1/p' \
    "$work/summary.txt")" '
  /^ +vertices [0-9]+, [0-9]+ measured/ { vertices = $2 + 0; measured = $3 + 0 }
  /^ +distance to the truth: RMS / { rms = $6 + 0; seen = 1 }
  END {
    if (!seen) { print "the summary has no distance of the merged mesh to the truth"; exit 1 }
    if (!(vertices > 0 && vertices < total)) { print "the merged mesh has " vertices " vertices, the views " total " points"; exit 1 }
    if (measured < 0.99 * vertices) { print "only " measured " of " vertices " vertices near the truth surface"; exit 1 }
    if (rms >= 100) { print "the merged mesh is " rms " um RMS from the truth, not under 100"; exit 1 }
  }' "$work/summary.txt" >&2 || fail "the merged mesh disagrees with the truth"
echo "demo_test: 8 views, every one within the truth's tolerance, and their merged mesh"
