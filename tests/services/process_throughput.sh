#!/usr/bin/env bash
# Throughput of `srq process` with 1 and 2 workers, as timed CLI runs.
# Usage: tests/services/process_throughput.sh SRQ_BINARY [REPETITIONS=10]
# Recordings (written to a temp dir):
#   av2_sample  the bundled sample as is (2 AV2 sweeps, ~99k points each)
#   av2_loop    20 frames cycling both AV2 sweeps (stamps inside the 0.1 s pose span)
#   kitti_loop  20 frames cycling the 3 KITTI HDL-64 frames (~122k points each). KITTI raw has no
#               poses here: the ego stands still on lane 1 of data/lanes/t_junction.yaml
#               (x = -20 m, y = -1.75 m, heading +x, lidar 1.73 m above the road).
# For every recording the runs alternate 1 and 2 workers (so both see the same machine load) and
# the script prints the median frames/s of the frame loop (srq's summary line: frames / wall time
# from the first frame to the last output) and of the whole process, and the 2-vs-1 ratios.
set -euo pipefail
srq=${1:?usage: $0 SRQ_BINARY [REPETITIONS]}
reps=${2:-10}
top=$(cd "$(dirname "$0")/../.." && pwd)
data="$top/data"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

av2="$data/av2_7fab2350"
mkdir -p "$tmp/av2_loop" "$tmp/kitti_loop"
{
  echo "clouds:"
  echo "  frame: ego"
  echo "  files:"
  for k in $(seq 0 19); do
    f=$([ $((k % 2)) -eq 0 ] && echo 315966265259836000 || echo 315966265360032000)
    echo "    - {file: $av2/$f.bin, stamp_ns: $((315966265259836000 + k * 5000000))}"
  done
  echo "poses: {file: $av2/sweep_poses_city_SE3_egovehicle.csv}"
  echo "sensor: {file: $av2/lidar_calibration_egovehicle_SE3_sensor.csv, name: up_lidar}"
  echo "lane_map: {file: $av2/log_map_archive_7fab2350-7eaf-3b7e-a39d-6937a4c1bede____PIT_city_47896.json, format: av2}"
  echo "route: [38114426, 38114349, 38114428, 38114332, 38109824]"
} >"$tmp/av2_loop/recording.yaml"
{
  echo "clouds:"
  echo "  frame: sensor"
  echo "  files:"
  for k in $(seq 0 19); do
    echo "    - {file: $data/kitti_raw/000000000$((k % 3)).bin, stamp_s: $(awk "BEGIN{print $k * 0.1}")}"
  done
  echo "poses: {file: poses.csv}"
  echo "sensor: {x: 0.0, y: 0.0, z: 1.73}"
  echo "lane_map: {file: $data/lanes/t_junction.yaml, format: yaml}"
  echo "route: [1, 2, 3]"
} >"$tmp/kitti_loop/recording.yaml"
printf 'stamp_s,x,y,z,roll,pitch,yaw\n0.0,-20,-1.75,0,0,0,0\n1.9,-20,-1.75,0,0,0,0\n' >"$tmp/kitti_loop/poses.csv"

median() { sort -g | awk '{a[NR]=$1} END{print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }

for rec in av2_sample av2_loop kitti_loop; do
  dir="$tmp/$rec"
  [ "$rec" = av2_sample ] && dir="$data/samples/av2_7fab2350"
  : >"$tmp/loop1" ; : >"$tmp/loop2" ; : >"$tmp/wall1" ; : >"$tmp/wall2"
  for r in $(seq 1 "$reps"); do
    for w in 1 2; do
      t0=$(date +%s.%N)
      line=$("$srq" process --recording "$dir" --out "$tmp/out" --overwrite --workers $w --quiet 2>/dev/null | head -n 1)
      t1=$(date +%s.%N)
      n=$(echo "$line" | sed -E 's/srq process: ([0-9]+) of.*/\1/')
      echo "$line" | sed -E 's/.*\(([0-9.]+) frames\/s.*/\1/' >>"$tmp/loop$w"
      awk "BEGIN{print $n / ($t1 - $t0)}" >>"$tmp/wall$w"
    done
  done
  l1=$(median <"$tmp/loop1"); l2=$(median <"$tmp/loop2")
  w1=$(median <"$tmp/wall1"); w2=$(median <"$tmp/wall2")
  printf '%-11s frame loop: 1 worker %6.2f fps, 2 workers %6.2f fps, ratio %.2f | whole process: %6.2f / %6.2f fps, ratio %.2f  (median of %d)\n' \
    "$rec" "$l1" "$l2" "$(awk "BEGIN{print $l2/$l1}")" "$w1" "$w2" "$(awk "BEGIN{print $w2/$w1}")" "$reps"
done
