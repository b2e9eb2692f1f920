#!/bin/bash
# Round 1 (22 Dec 2026): the same binary with --mark-reuse 0 and 0.25, adjacent per scene.
cd /work/main
S=../shared/scenes
B=build/bin/lightcast
export EGL_PLATFORM=surfaceless
COMMON="--lightmap 512 --client-size 480x270 --move-frames 20 --idle-frames 5 --share-frames 0 --fill-rows 128"
declare -A F
F[cornell]="--scene builtin:cornell"
F[sponza]="--scene $S/sponza/sponza.gltf --light directional_dir=0.2,-1,0.3_intensity=4 --no-default-light --look-at -1100,250,-50,800,450,50 --fov 60"
F[sibenik]="--scene $S/sibenik/sibenik.gltf --light point_pos=0,7.64692,0_intensity=712.138 --no-default-light"
F[conference]="--scene $S/conference/conference.gltf --light point_pos=332.84,487.022,-193.586_intensity=2.68033e+06 --no-default-light"
for s in sponza sibenik conference cornell; do
  for r in 0 0.25; do
    flags=$(echo ${F[$s]})
    args=()
    for a in $flags; do args+=("${a//_/ }"); done
    echo "== $s reuse $r $(date +%T)"
    /usr/bin/time -f "%e s" $B bench vrlm "${args[@]}" $COMMON --mark-reuse $r --out /tmp/mr/$s/reuse$r > /tmp/mr/$s-reuse$r.log 2>&1
    tail -3 /tmp/mr/$s-reuse$r.log
  done
done
echo done $(date +%T)
