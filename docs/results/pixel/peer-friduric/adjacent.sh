#!/bin/bash
# Adjacent rounds on one machine: the Friduric peer (scripts/peer-friduric build ... PEER_DIR),
# then lightcast bench pixel at the same sizes and 64^3 voxels. Usage: adjacent.sh PEER_DIR OUT [ROUNDS]
# (the logs beside this file: two calls, ROUNDS 2 each; run from the repository root).
peer=$1; out=$2; rounds=${3:-2}
for r in $(seq 1 "$rounds"); do
  for size in 640x480 1280x720; do
    echo "== round $r friduric $size"; date +%T
    scripts/peer-friduric run "$peer" "$size" 5
  done
  echo "== round $r lightcast"; date +%T
  EGL_PLATFORM=surfaceless build/bin/lightcast bench pixel --lightmap 256 --sizes 640x480,1280x720 --voxel-list 64 \
      --frames 3 --out "$out/lc-r$r" 2>&1 | grep -v "^\[" | tail -4
done
date +%T
