#!/usr/bin/env bash
# The srq binary maps neither PCL's io nor OpenCV's imgcodecs (nor what they pull in: VTK, GDAL,
# OpenNI) at start-up; the codecs plugin reads PCD clouds (and map_server images) on first use,
# PNG/TIFF output needs no plugin, and a missing plugin is one clear error naming the file it was
# needed for.
# Usage: codecs_plugin_test.sh SRQ_BINARY PLUGIN DATA_DIR
set -euo pipefail
srq=$1
plugin=$2
data=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "codecs_plugin_test: $*" >&2; exit 1; }

needed=$(readelf -d "$srq" | grep NEEDED || true)
for lib in libpcl_io libopencv_imgcodecs; do
  if grep -q "$lib" <<<"$needed"; then fail "$srq still NEEDs $lib"; fi
done
loaded=$(ldd "$srq")
for lib in libvtk libgdal libOpenNI libpcl_io libopencv_imgcodecs; do
  if grep -q "$lib" <<<"$loaded"; then fail "$srq still loads $lib at start-up"; fi
done
# The plugin is what carries them.
# (Read into a variable first: `readelf | grep -q` under pipefail fails when grep exits early.)
plugin_needed=$(readelf -d "$plugin")
grep -q "libpcl_io" <<<"$plugin_needed" || fail "$plugin does not link libpcl_io"
grep -q "libopencv_imgcodecs" <<<"$plugin_needed" || fail "$plugin does not link imgcodecs"

# A small ASCII PCD cloud: reading it is the plugin's work (PCL's PCDReader).
pcd="$tmp/cloud.pcd"
{
  printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n'
  printf 'WIDTH 400\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 400\nDATA ascii\n'
  for i in $(seq 0 399); do
    awk -v i="$i" 'BEGIN{a = i * 6.2831853 / 400; printf "%.3f %.3f %.3f\n", 10*cos(a), 10*sin(a), (i % 4) * 0.5 - 1.2}'
  done
} >"$pcd"

# With the plugin: the cloud is read, and the PNG (written without the plugin) exists.
out=$("$srq" visibility --cloud "$pcd" --out "$tmp/ok")
grep -q "points read 400" <<<"$out" || fail "PCD not read: $out"
[ -s "$tmp/ok/visibility.png" ] || fail "visibility.png not written"
head -c 8 "$tmp/ok/visibility.png" | od -An -c | grep -q "P   N   G" || fail "not a PNG"

# Without it: a KITTI cloud and the PNG still work (no plugin needed)...
SRQ_CODECS_PLUGIN="$tmp/none/libsrq_codecs.so" "$srq" visibility \
  --cloud "$data/kitti_raw/0000000000.bin" --out "$tmp/kitti" >/dev/null ||
  fail "a KITTI cloud needs no plugin"
[ -s "$tmp/kitti/visibility.png" ] || fail "visibility.png not written without the plugin"
# ... and the PCD read fails: exit status 2, the error names the cloud and where it looked.
set +e
err=$(SRQ_CODECS_PLUGIN="$tmp/none/libsrq_codecs.so" "$srq" visibility --cloud "$pcd" \
        --out "$tmp/missing" 2>&1 >/dev/null)
status=$?
set -e
[ "$status" -eq 2 ] || fail "missing plugin: exit status $status, expected 2 ($err)"
want="$pcd: srq's codecs plugin libsrq_codecs.so (PCD reading, PNG/TIFF images) is missing; looked at: $tmp/none/libsrq_codecs.so"
grep -qF "$want" <<<"$err" || fail "missing plugin: unexpected error: $err"

# srq process --video needs the plugin too: refused before any frame, naming the video.
set +e
err=$(SRQ_CODECS_PLUGIN="$tmp/none/libsrq_codecs.so" "$srq" process \
        --recording "$data/samples/av2_7fab2350" --out "$tmp/proc" --video "$tmp/v.avi" 2>&1 >/dev/null)
status=$?
set -e
[ "$status" -eq 2 ] || fail "video without plugin: exit status $status, expected 2 ($err)"
grep -qF "$tmp/v.avi: cannot write video (srq codecs plugin: srq's codecs plugin libsrq_codecs.so" \
  <<<"$err" || fail "video without plugin: unexpected error: $err"

# A file that is not the plugin is refused naming it (not a crash).
printf 'not a shared object' >"$tmp/fake.so"
set +e
err=$(SRQ_CODECS_PLUGIN="$tmp/fake.so" "$srq" visibility --cloud "$pcd" --out "$tmp/fake" \
        2>&1 >/dev/null)
status=$?
set -e
[ "$status" -eq 2 ] || fail "fake plugin: exit status $status, expected 2 ($err)"
grep -qF "$tmp/fake.so: cannot load srq's codecs plugin" <<<"$err" || fail "fake plugin: $err"
echo "codecs_plugin_test: ok"
