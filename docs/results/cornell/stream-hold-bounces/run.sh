#!/bin/bash
cd /work/main
S=../shared/scenes
B=build/bin/lightcast
export EGL_PLATFORM=surfaceless
declare -A F
F[cornell]="--scene builtin:cornell"
F[cornell-glossy]="--scene builtin:cornell-glossy"
F[sponza]="--scene $S/sponza/sponza.gltf --light directional_dir=0.2,-1,0.3_intensity=4 --no-default-light --look-at -1100,250,-50,800,450,50 --fov 60"
F[sibenik]="--scene $S/sibenik/sibenik.gltf --light point_pos=0,7.64692,0_intensity=712.138 --no-default-light"
F[conference]="--scene $S/conference/conference.gltf --light point_pos=332.84,487.022,-193.586_intensity=2.68033e+06 --no-default-light"
argsof() { args=(); for a in ${F[$1]}; do args+=("${a//_/ }"); done; }
argsof sponza
echo "== vrlm sponza $(date +%T)"
$B bench vrlm "${args[@]}" --lightmap 512 --client-size 480x270 --move-frames 20 --idle-frames 5 --share-frames 0 --fill-rows 128 --out /tmp/mr/sponza/reuse0.25-counted > /tmp/mr/sponza-counted.log 2>&1
for s in cornell sibenik conference sponza cornell-glossy; do
  argsof $s
  for h in off on; do
    echo "== $s hold-bounces $h $(date +%T)"
    /usr/bin/time -f "%e s" $B bench stream "${args[@]}" --lightmap 512 --move-frames 40 --idle-frames 30 --clients 1 --streams directional --client-size 1920x1080 --specular directional --pixel-crf 18 --crf 18 --hold-bounces $h --out /tmp/hb/$s/$h > /tmp/hb/$s-$h.log 2>&1
    grep -E "kbit|SSIM|s$" /tmp/hb/$s-$h.log | tail -6
  done
done
echo done $(date +%T)
