#!/usr/bin/env bash
# Installs the build tree into a fresh prefix and builds + runs a downstream CMake project against
# it with find_package(srq). Usage: install_test.sh BUILD_DIR SOURCE_DIR CXX_COMPILER
set -euo pipefail
build_dir=$1
source_dir=$2
cxx=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"

cmake --install "$build_dir" --prefix "$prefix" >"$work/install.log"
for f in bin/srq bin/srq-perception-service bin/srq-planner-service bin/srq-replay bin/srq-monitor \
         bin/srq-eval \
         include/srq/risk/srq.hpp include/srq/planning/speed_optimizer.hpp \
         include/srq/mapping/visibility_raster.hpp share/srq/config/srq.yaml \
         lib/cmake/srq/srqConfig.cmake lib/cmake/srq/srqTargets.cmake; do
  if ! ls "$prefix"/$f >/dev/null 2>&1 && ! ls "$prefix"/lib/*/cmake/srq/"$(basename "$f")" >/dev/null 2>&1; then
    echo "install_test: $f missing from the installed tree" >&2
    exit 1
  fi
done
"$prefix/bin/srq" --help >/dev/null
# The codecs plugin (PCD reading) is installed beside the libraries and the installed srq finds
# it there: reading a PCD cloud needs it.
plugin=$(ls "$prefix"/lib/srq/libsrq_codecs.so "$prefix"/lib/*/srq/libsrq_codecs.so 2>/dev/null | head -n 1 || true)
[ -n "$plugin" ] || { echo "install_test: lib/srq/libsrq_codecs.so missing" >&2; exit 1; }
{
  printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n'
  printf 'VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n5 0 0\n0 5 0\n-5 0 0\n'
} >"$work/cloud.pcd"
# (LD_DEBUG=files names each library as it is loaded: the installed plugin, not the build tree's.)
LD_DEBUG=files "$prefix/bin/srq" visibility --cloud "$work/cloud.pcd" --out "$work/visibility" \
  >/dev/null 2>"$work/ld_debug.log"
grep -qF "file=$plugin " "$work/ld_debug.log" ||
  { echo "install_test: the installed srq did not load $plugin" >&2; exit 1; }
[ -s "$work/visibility/visibility.png" ] || { echo "install_test: no visibility.png" >&2; exit 1; }

cmake -S "$source_dir/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=Release >"$work/configure.log" 2>&1 ||
  { cat "$work/configure.log" >&2; exit 1; }
cmake --build "$work/consumer" >"$work/build.log" 2>&1 || { cat "$work/build.log" >&2; exit 1; }
"$work/consumer/srq_consumer" "$source_dir/data/lanes/t_junction.yaml"
