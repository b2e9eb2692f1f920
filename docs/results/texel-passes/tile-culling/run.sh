#!/bin/bash
# 22 Dec 2026 (fourteenth session), round 1 with the defaults, round 2 with SCENES="sponza conference" OUT=/tmp/tc2: the same binary with --mark-cull off and on, adjacent per scene
# (a copy of build/bin/lightcast and shaders/ in /tmp/lc-bench). Outputs under $OUT (default /tmp/tc)/<scene>/cull-<off|on>.
cd /work/main
S=../shared/scenes
B=/tmp/lc-bench/lightcast
export LIGHTCAST_SHADER_DIR=/tmp/lc-bench/shaders
export EGL_PLATFORM=surfaceless
COMMON="--lightmap 512 --client-size 480x270 --move-frames 20 --idle-frames 5 --share-frames 0 --fill-rows 128"
declare -A F
F[cornell]="--scene builtin:cornell"
F[sponza]="--scene $S/sponza/sponza.gltf --light directional_dir=0.2,-1,0.3_intensity=4 --no-default-light --look-at -1100,250,-50,800,450,50 --fov 60"
F[sibenik]="--scene $S/sibenik/sibenik.gltf --light point_pos=0,7.64692,0_intensity=712.138 --no-default-light"
F[conference]="--scene $S/conference/conference.gltf --light point_pos=332.84,487.022,-193.586_intensity=2.68033e+06 --no-default-light"
mkdir -p ${OUT:-/tmp/tc}
for s in ${SCENES:-sponza sibenik conference cornell}; do
  for c in off on; do
    args=()
    for a in ${F[$s]}; do args+=("${a//_/ }"); done
    echo "== $s cull $c $(date +%T)"
    /usr/bin/time -f "%e s" $B bench vrlm "${args[@]}" $COMMON --mark-cull $c --out ${OUT:-/tmp/tc}/$s/cull-$c > ${OUT:-/tmp/tc}/$s-cull-$c.log 2>&1
    tail -3 ${OUT:-/tmp/tc}/$s-cull-$c.log
  done
done
echo done $(date +%T)
