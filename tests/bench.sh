#!/bin/sh
# make bench: instructions per frame and per covered pixel (valgrind callgrind,
# counting only inside pl_render: transform, dicing, visibility, shading, pixel
# packing, emission into the memory port; no file parsing, no PNG writing).
# The camera is the foundation's test camera (about 26,000 covered pixels of the
# teapot at 320x240), one directional light (the default), rgb888.
# Usage: tests/bench.sh BUILD_DIR
set -e
B=${1:-build}
R=$B/bin/plrender
command -v valgrind >/dev/null || { echo "bench: valgrind is missing (sh .ci/deps.sh)"; exit 1; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fails=0
row() { # scene size algo shade [extra options]
  scene=$1 size=$2 algo=$3 shade=$4; shift 4
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg" --toggle-collect=pl_render \
    "$R" $scene --size "$size" --algo "$algo" --shade "$shade" --stats --no-progress \
    --eye 0,-8,4 --at 0,0,1.2 --up 0,0,1 --fov 35 --format rgb888 \
    -o "$tmp/o.ppm" "$@" >/dev/null 2>"$tmp/err" || {
      printf '| %-8s | %-7s | %-10s | %-7s | %-8s | FAILED: %s |\n' "$(basename "$scene" .bpt)" "$size" "$algo" "$shade" "$*" \
        "$(grep -E '^plrender:' "$tmp/err" | head -1)"; fails=$((fails + 1)); return 0; }
  ir=$(sed -n 's/^summary: *//p' "$tmp/cg" | awk '{print $1}')
  st=$(grep -E '^algo=' "$tmp/err" | tail -1)
  cov=$(echo "$st" | sed -E 's/.*covered=([0-9]+).*/\1/')
  ap=$(echo "$st" | sed -E 's/.*arena_peak=([0-9]+).*/\1/')
  fb=$(echo "$st" | sed -E 's/.*framebuffer=([0-9]+).*/\1/')
  name=$(basename "$scene" .bpt)
  printf '| %-8s | %-7s | %-10s | %-7s | %-8s | %7s | %12s | %8s | %9s | %9s |\n' \
    "$name" "$size" "$algo" "$shade" "$*" "$cov" "$ir" "$((ir / (cov > 0 ? cov : 1)))" "$ap" "$fb"
}
echo "| scene    | size    | algo       | shade   | options  | covered | instr/frame  | /pixel   | arena     | framebuf  |"
echo "|----------|---------|------------|---------|----------|---------|--------------|----------|-----------|-----------|"
for size in 320x240 640x480; do
  for shade in flat gouraud phong exact; do
    row teapot $size zbuffer $shade --dice 8
  done
  row teapot $size catmull exact
done
# issue 3: the polygon methods (patches diced), and a 2,000-triangle mesh
for size in 320x240 640x480; do
  for dice in 8 16; do
    row teapot $size watkins gouraud --dice $dice
    [ $dice = 16 ] && row teapot $size zbuffer gouraud --dice $dice
    row teapot $size warnock gouraud --dice $dice --band 16
    row teapot $size nns gouraud --dice $dice
  done
done
row teapot 320x240 watkins gouraud --dice 8 --aa 4
row teapot 320x240 catmull-newell exact
for algo in watkins zbuffer warnock nns; do
  row tests/data/tri2000.obj 320x240 $algo gouraud
done
# issue 7: the surface analysis modes against plain exact shading (each method's
# first row), per covered pixel; the legend is drawn (its pixels are not counted
# as covered) and the automatic range's (s, t) samples are included
for algo in zbuffer watkins pixel; do
  "$R" --help | grep -q "^methods:.* $algo\( \|$\)" || continue
  row teapot 320x240 $algo exact
  for mode in gauss mean kmin kmax radius zebra highlight isophote draft continuity; do
    row teapot 320x240 $algo exact --analysis $mode
  done
done
[ "$fails" -eq 0 ] || { echo "bench: $fails rows failed"; exit 1; }
