#!/bin/sh
# Figures of docs/shadows-raytrace.md: instructions per covered pixel inside
# pl_render (callgrind --toggle-collect=pl_render) and arena bytes, for the
# shadow methods and the ray tracer on the teapot over a floor, 320x240.
#   sh tests/bench_shadows.sh [BUILD]      (default build; needs valgrind)
B=${1:-build}/bin/plrender
T=tests/data/teapot.bpt
VIEW="--size 320x240 --eye 6,-9,6 --at 0,0,1 --light -2,-1,1.5"
row() {
	name=$1; shift
	out=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null --toggle-collect=pl_render \
	      $B "$@" $VIEW --stats -o /tmp/pl_bench_shadows.png 2>&1)
	ir=$(printf '%s\n' "$out" | sed -n 's/.*refs: *//p' | tr -d ,)
	st=$(printf '%s\n' "$out" | grep '^algo=')
	cov=$(printf '%s\n' "$st" | sed -n 's/.*covered=\([0-9]*\).*/\1/p')
	peak=$(printf '%s\n' "$st" | sed -n 's/.*arena_peak=\([0-9]*\).*/\1/p')
	fb=$(printf '%s\n' "$st" | sed -n 's/.*framebuffer=\([0-9]*\).*/\1/p')
	bound=$(printf '%s\n' "$st" | sed -n 's/.* arena=\([0-9]*\).*/\1/p')
	printf '| %-34s | %8s | %12s | %6d | %9s | %9s | %9s |\n' "$name" "$cov" "$ir" \
	       $((ir / (cov > 0 ? cov : 1))) "$peak" "$fb" "$bound"
}
echo "| mode | covered px | instructions | per covered px | arena peak | of which frame/depth buffers | arena_bytes bound |"
echo "|---|---|---|---|---|---|---|"
row "zbuffer, no shadows" $T tests/data/floor.obj --algo zbuffer
row "zbuffer + williams 512x512" $T tests/data/floor.obj --algo zbuffer --shadows williams
row "zbuffer + williams, pcf 3" $T tests/data/floor.obj --algo zbuffer --shadows williams --pcf 3
row "zbuffer + volume" $T tests/data/floor.obj --algo zbuffer --shadows volume
row "watkins, no shadows" $T tests/data/floor.obj --algo watkins
row "watkins + williams 512x512" $T tests/data/floor.obj --algo watkins --shadows williams
row "watkins + volume" $T tests/data/floor.obj --algo watkins --shadows volume
row "raytrace depth 0" $T tests/data/floor.obj --algo raytrace
row "raytrace depth 0 + shadow rays" $T tests/data/floor.obj --algo raytrace --shadows williams
row "raytrace mirror teapot, depth 3" $T tests/data/checker.obj --algo raytrace --shadows williams --depth 3 --material 0.35,0.35,0.4,0.7,80,0,0.6
row "raytrace glass teapot, depth 6" $T tests/data/checker.obj --algo raytrace --shadows williams --depth 6 --material 0.05,0.05,0.05,0.8,120,0.9,0.1,1.5
rm -f /tmp/pl_bench_shadows.png
