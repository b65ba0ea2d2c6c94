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
row teapot 320x240 watkins phong --dice 8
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
# issue 4: the patch scan-line methods (patches drawn directly) and the
# foundation's baselines, cost against accuracy: the normal error (degrees) and
# the coverage against the exact ray cast (tests/test_patch_methods --measure:
# pixels whose centre coverage differs, and their largest distance from the exact
# silhouette, pixels). The teapot with the foundation camera, the teacup and the
# teaspoon with plrender's fitted view (the foundation camera leaves the spoon
# 128 pixels). docs/hybrid.md plots this table (docs/plot_bench.py).
M=$B/tests/test_patch_methods
prow() { # scene size algo shade [extra options]
  scene=$1 size=$2 algo=$3 shade=$4; shift 4
  name=$(basename "$scene" .bpt)
  cam="--eye 0,-8,4 --at 0,0,1.2 --up 0,0,1 --fov 35"; fit=""
  [ "$name" = teapot ] || { cam=""; fit="--fit"; }
  valgrind --tool=callgrind --callgrind-out-file="$tmp/cg" --toggle-collect=pl_render \
    "$R" "$scene" --size "$size" --algo "$algo" --shade "$shade" --stats --no-progress \
    $cam --format rgb888 -o "$tmp/o.ppm" "$@" >/dev/null 2>"$tmp/err" &&
  acc=$("$M" --measure "$scene" "$size" "$algo" "$shade" $fit "$@" 2>"$tmp/err2") || {
      printf '| %-8s | %-7s | %-10s | %-7s | %-26s | FAILED: %s |\n' "$name" "$size" "$algo" "$shade" "$*" \
        "$(cat "$tmp/err" "$tmp/err2" | grep -E '^(plrender|measure):' | head -1)"; fails=$((fails + 1)); return 0; }
  ir=$(sed -n 's/^summary: *//p' "$tmp/cg" | awk '{print $1}')
  st=$(grep -E '^algo=' "$tmp/err" | tail -1)
  cov=$(echo "$st" | sed -E 's/.*covered=([0-9]+).*/\1/')
  ap=$(echo "$st" | sed -E 's/.*arena_peak=([0-9]+).*/\1/')
  fb=$(echo "$st" | sed -E 's/.*framebuffer=([0-9]+).*/\1/')
  get() { echo "$acc" | sed -E "s/.*$1=([^ ]+).*/\1/"; }
  printf '| %-8s | %-7s | %-10s | %-7s | %-26s | %7s | %12s | %8s | %9s | %9s | %7s | %7s | %7s | %6s | %4s |\n' \
    "$name" "$size" "$algo" "$shade" "$*" "$cov" "$ir" "$((ir / (cov > 0 ? cov : 1)))" "$ap" "$fb" \
    "$(get n_mean)" "$(get n_p99)" "$(get n_max)" "$(get cover_bad)" "$(get sil_max)"
}
if [ -x "$M" ]; then
  echo
  echo "| scene    | size    | algo       | shade   | options                    | covered | instr/frame  | /pixel   | arena     | framebuf  | n mean  | n p99   | n max   | covbad | sil  |"
  echo "|----------|---------|------------|---------|----------------------------|---------|--------------|----------|-----------|-----------|---------|---------|---------|--------|------|"
  for scene in teapot tests/data/teacup.bpt tests/data/teaspoon.bpt; do
    [ "$scene" = teapot ] && scene=tests/data/teapot.bpt
    for size in 320x240 640x480; do
      prow $scene $size pixel exact
      prow $scene $size hybrid exact --tol 0.1
      prow $scene $size hybrid exact --tol 0.1 --blend-order 3
      prow $scene $size hybrid exact --tol 1
      for o in 1 3 5; do prow $scene $size blend exact --blend-order $o; done
      prow $scene $size blinn exact
      prow $scene $size blinn gouraud
      prow $scene $size whitted exact
      prow $scene $size whitted exact --curves 8
      for dice in 4 8 16; do
        for shade in flat gouraud phong; do prow $scene $size zbuffer $shade --dice $dice; done
      done
      prow $scene $size catmull exact
    done
  done
fi
[ "$fails" -eq 0 ] || { echo "bench: $fails rows failed"; exit 1; }
