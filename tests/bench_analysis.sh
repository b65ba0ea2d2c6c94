#!/bin/sh
# Cost of the surface analysis modes (README, docs/analysis.md): instructions
# inside pl_render (callgrind --toggle-collect=pl_render) per covered pixel for
# each mode against plain exact shading of the same method, the teapot at
# 320x240 with the bench camera (tests/bench.sh), legend and automatic range
# included (the legend's pixels are not counted as covered).
#   sh tests/bench_analysis.sh [BUILD] [METHOD...]   (default build; zbuffer watkins pixel)
B=${1:-build}/bin/plrender
[ $# -gt 0 ] && shift
METHODS=${*:-zbuffer watkins pixel}
command -v valgrind >/dev/null || { echo "bench_analysis: valgrind is missing"; exit 1; }
CAM="--size 320x240 --eye 0,-8,4 --at 0,0,1.2 --up 0,0,1 --fov 35 --format rgb888 --no-progress"
per_px() { # options...: instructions per covered pixel
	out=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null --toggle-collect=pl_render \
	      $B tests/data/teapot.bpt $CAM --shade exact --stats -o /tmp/pl_bench_ana.ppm "$@" 2>&1)
	ir=$(printf '%s\n' "$out" | sed -n 's/.*refs: *//p' | tr -d ,)
	cov=$(printf '%s\n' "$out" | grep '^algo=' | sed -n 's/.*covered=\([0-9]*\).*/\1/p')
	echo $((ir / (cov > 0 ? cov : 1)))
}
printf '| mode |'; for m in $METHODS; do printf ' %s | ratio |' "$m"; done; echo
printf '|---|'; for m in $METHODS; do printf -- '---|---|'; done; echo
base=""
for m in $METHODS; do base="$base $(per_px --algo $m)"; done
printf '| exact shading |'; for b in $base; do printf ' %s | 1 |' "$b"; done; echo
for mode in gauss mean kmin kmax radius zebra highlight isophote draft continuity; do
	printf '| %s |' $mode
	set -- $base
	for m in $METHODS; do
		v=$(per_px --algo $m --analysis $mode)
		printf ' %s | %s |' "$v" "$(awk -v a="$v" -v b="$1" 'BEGIN { printf "%.2f", a / b }')"
		shift
	done
	echo
done
rm -f /tmp/pl_bench_ana.ppm
