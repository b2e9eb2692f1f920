#!/bin/sh
# lightcast serve without --scene-dir writes the atlased scene to a fresh
# folder under /tmp and removes it when it exits on SIGTERM.
# Usage: serve_scene_dir.sh LIGHTCAST
set -u
lc="$1"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
"$lc" serve --lightmap 32 --voxels 16 --port 0 --bounces 1 >"$log" 2>&1 &
pid=$!
dir=""
for _ in $(seq 1 600); do
  grep -q "lightcast serving" "$log" && break
  kill -0 "$pid" 2>/dev/null || { cat "$log"; echo "FAIL: serve exited early"; exit 1; }
  sleep 0.2
done
dir="$(sed -n 's/.*the atlased scene is in \(.*\) (removed on exit).*/\1/p' "$log" | head -n 1)"
[ -n "$dir" ] || { kill "$pid"; cat "$log"; echo "FAIL: no scene folder logged"; exit 1; }
[ -f "$dir/scene.gltf" ] || { kill "$pid"; echo "FAIL: $dir/scene.gltf missing while serving"; exit 1; }
kill -TERM "$pid"
wait "$pid"
rc=$?
[ "$rc" -eq 0 ] || { cat "$log"; echo "FAIL: serve exited $rc on SIGTERM"; exit 1; }
[ ! -e "$dir" ] || { echo "FAIL: $dir left behind"; exit 1; }
echo "scene folder $dir served and removed on SIGTERM: ok"
