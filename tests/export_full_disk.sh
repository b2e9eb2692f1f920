#!/usr/bin/env bash
# The studio's export onto a full disk (a file-size limit, RLIMIT_FSIZE, makes
# every write past 20 kB fail as ENOSPC would): a clear error, no half-written
# or temporary file left, and the earlier export untouched.
#   tests/export_full_disk.sh path/to/lightcast-studio
set -u
studio=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
export EGL_PLATFORM=${EGL_PLATFORM:-surfaceless}
"$studio" --lightmap 64 --voxels 32 --export "$dir/export" >"$dir/first.log" 2>&1 || { cat "$dir/first.log"; echo "FAIL the first export"; exit 1; }
before=$(cd "$dir/export" && ls -A | sort && sha256sum -- *)
# Ignored SIGXFSZ is inherited through exec: writes past the limit fail with EFBIG.
(trap '' XFSZ; exec prlimit --fsize=20000 -- "$studio" --lightmap 64 --voxels 32 --export "$dir/export") >"$dir/full.log" 2>&1
status=$?
cat "$dir/full.log"
after=$(cd "$dir/export" && ls -A | sort && sha256sum -- *)
fail=0
[ "$status" -ne 0 ] || { echo "FAIL the export onto a full disk exited 0"; fail=1; }
grep -q "failed, nothing was replaced: .*cannot write" "$dir/full.log" || { echo "FAIL no clear error"; fail=1; }
[ "$before" = "$after" ] || { echo "FAIL the earlier export changed:"; diff <(echo "$before") <(echo "$after"); fail=1; }
[ "$fail" -eq 0 ] && echo "export onto a full disk: clear error, earlier export intact, no temporary files"
exit $fail
