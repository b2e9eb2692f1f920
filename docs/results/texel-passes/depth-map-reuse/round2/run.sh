#!/bin/bash
# Round 2 (22 Dec 2026): before = --mark-reuse 0, reuse = 0.25, with the shaders of the commit; "both" also
# tried a group-aggregated append in vrlm_mark.comp (not adopted: no measurable gain; its files not kept).
while pgrep -f "hb/run.sh" > /dev/null; do sleep 5; done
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
  args=(); for a in ${F[$s]}; do args+=("${a//_/ }"); done
  for cfg in "before 0 /tmp/shB" "reuse 0.25 /tmp/shB" "both 0.25 /work/main/shaders"; do
    set -- $cfg
    echo "== $s $1 $(date +%T)"
    LIGHTCAST_SHADER_DIR=$3 /usr/bin/time -f "%e s" $B bench vrlm "${args[@]}" $COMMON --mark-reuse $2 --out /tmp/mr2/$s/$1 > /tmp/mr2/$s-$1.log 2>&1
    tail -1 /tmp/mr2/$s-$1.log
  done
done
echo done $(date +%T)
