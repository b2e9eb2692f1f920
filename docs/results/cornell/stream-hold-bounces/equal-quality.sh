#!/bin/bash
while pgrep -f "mr/run2.sh" > /dev/null; do sleep 5; done
cd /work/main
S=../shared/scenes
B=build/bin/lightcast
export EGL_PLATFORM=surfaceless
declare -A F
F[cornell]="--scene builtin:cornell"
F[conference]="--scene $S/conference/conference.gltf --light point_pos=332.84,487.022,-193.586_intensity=2.68033e+06 --no-default-light"
for run in "cornell 12" "cornell 15" "conference 12" "conference 15"; do
  set -- $run
  args=(); for a in ${F[$1]}; do args+=("${a//_/ }"); done
  echo "== $1 crf $2 hold-bounces on $(date +%T)"
  $B bench stream "${args[@]}" --lightmap 512 --move-frames 40 --idle-frames 30 --clients 1 --streams directional --client-size 1920x1080 --specular directional --pixel-crf 18 --crf $2 --hold-bounces on --out /tmp/hb/eq/$1/crf$2 > /tmp/hb/eq-$1-$2.log 2>&1
  grep -E "directional streams|picture" /tmp/hb/eq-$1-$2.log
done
echo done $(date +%T)
