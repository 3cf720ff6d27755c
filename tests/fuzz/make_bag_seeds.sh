#!/usr/bin/env bash
# Seeds of the bag_storage fuzz target: a two-frame recording of the AV2 sample's scene with
# 16-point clouds, written by `srq bag write` as sqlite3 and as MCAP (uncompressed, zstd, lz4),
# each file prefixed with the target's storage byte (0 sqlite3, 1 MCAP).
# Usage: tests/fuzz/make_bag_seeds.sh SRQ_BINARY   (writes tests/fuzz/corpus/bag_storage/)
set -euo pipefail
top=$(cd "$(dirname "$0")/../.." && pwd)
srq=$1
sample="$top/data/samples/av2_7fab2350"
out="$top/tests/fuzz/corpus/bag_storage"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The first 16 points of each sweep (KITTI layout: 16 bytes a point).
sed -n 's/.*{file: \([^,]*\), stamp_ns: \([0-9]*\)}.*/\1 \2/p' "$sample/recording.yaml" |
  while read -r file stamp; do head -c 256 "$sample/$file" > "$tmp/$stamp.bin"; done
sed -e "s#file: \.\./\.\./av2_7fab2350/\([0-9]*\)\.bin#file: $tmp/\1.bin#" \
    -e "s#file: \.\./\.\./#file: $sample/../../#" "$sample/recording.yaml" > "$tmp/recording.yaml"
mkdir -p "$out"
write() {  # name storage compression selector
  "$srq" bag write --recording "$tmp/recording.yaml" --out "$tmp/$1" --storage "$2" \
    --compression "$3" > /dev/null
  local file
  file=$(find "$tmp/$1" -name '*.db3' -o -name '*.mcap' | head -n 1)
  { printf "\\x$4"; cat "$file"; } > "$out/$1"
}
write sqlite3 sqlite3 none 00
write mcap_none mcap none 01
write mcap_zstd mcap zstd 01
write mcap_lz4 mcap lz4 01
ls -l "$out"
