#!/bin/sh
# Regenerates the analysis gallery (docs/analysis/*.png): the tea set and the
# continuity test model in every analysis mode, legends drawn by the core.
#   sh docs/analysis/gallery.sh [build/bin/plrender]
set -e
R=${1:-build/bin/plrender}
D=$(dirname "$0")
ALGO=pixel
"$R" --help | grep -q "^methods:.* pixel" || ALGO=catmull
MODES="gauss mean kmin kmax radius zebra highlight isophote draft continuity"
shot() { # name scene view... -- mode extra...
  name=$1 scene=$2; shift 2
  for m in $MODES; do
    "$R" "$scene" --size 400x300 --algo $ALGO --analysis $m --no-progress "$@" -o "$D/$name-$m.png"
  done
}
shot teapot tests/data/teapot.bpt --eye 0,-7,4 --at 0,0,1.2 --up 0,0,1
shot teacup tests/data/teacup.bpt --eye 1.6,3.2,3.0 --at 0,0.35,0 --up 0,1,0 --pull 0,1,0
shot teaspoon tests/data/teaspoon.bpt --eye 0.85,-0.25,1.3 --at 0,-0.4,0 --up 0,0,1
shot continuity tests/data/continuity.bpt --eye 2.5,-5.0,4.2 --at 2.5,0.75,0.0 --up 0,0,1 --lines 0,1,0
