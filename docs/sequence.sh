#!/usr/bin/env bash
# Makes docs/sequence.png: every 6th frame of the animated default scene
# (assets/default/room_animated.gltf, 24 fps) at 320x180, rendered as one
# sequence through one Renderer, labelled and tiled with ImageMagick
# (apt-get install imagemagick). Run from the repository root after a build.
set -euo pipefail
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
build/app/tessera render assets/default/room_animated.gltf --quiet --width 320 --height 180 \
  --frames 0-42x6 -o "$tmp/room.##.exr" --png "$tmp/room.##.png"
for f in "$tmp"/room.*.png; do
  n=${f##*/room.}; n=${n%.png}
  convert "$f" -gravity SouthWest -fill white -pointsize 14 -annotate +6+4 "frame $n" "$tmp/l_$n.png"
done
montage "$tmp"/l_*.png -tile 4x2 -geometry +2+2 -background black docs/sequence.png
