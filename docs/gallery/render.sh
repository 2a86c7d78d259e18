#!/bin/sh
# Renders the README's gallery (docs/gallery/*.png) and the contact sheet of
# every sample model in ../shared/assets (docs/contact-sheet.png), with the
# default options (exposure 0, neutral tone mapping, 8-bit PNG); the contact
# sheet shows each model with --exposure auto beside it. The one exception:
# GdxSpotLightTest has no camera, and the default view sees its slab edge-on,
# which its spot light never reaches, so it is viewed with
# --look-from 4,9,7 --look-at 0,0,0.
#
# From the repository root, after building: sh docs/gallery/render.sh
# Needs ImageMagick's montage for the contact sheet (apt-get install imagemagick).
# TESSERA (default build/app/tessera) and SHARED (default ../shared/assets)
# override the tool and the models' folder.
set -eu

TESSERA=${TESSERA:-build/app/tessera}
SHARED=${SHARED:-../shared/assets}
out=docs/gallery
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The default scene in the four variants, and with Blinn-Phong specular.
"$TESSERA" render assets/default/room.gltf --quiet --width 480 --height 270 \
  --shading phong,gouraud,flat,toon -o "$tmp/room.exr" --png "$tmp/room.png"
for v in phong gouraud flat toon; do cp "$tmp/room.$v.png" "$out/room.$v.png"; done
"$TESSERA" render assets/default/room.gltf --quiet --width 480 --height 270 \
  --specular blinn -o "$tmp/blinn.exr" --png "$out/room.blinn.png"

# Extra arguments for a model, by its entry file's name.
view() {
  case "$1" in
    spotLightTest) echo "--look-from 4,9,7 --look-at 0,0,0" ;;
    *) echo "" ;;
  esac
}

# Every model (its entry file is the folder's .gltf or .glb); the contact
# sheet's tiles collect in the positional parameters as -label TEXT FILE.
set --
for dir in "$SHARED"/*/; do
  entry=""
  for f in "$dir"*.gltf "$dir"*.glb; do
    if [ -f "$f" ]; then entry=$(basename "$f"); break; fi
  done
  [ -n "$entry" ] || continue
  name=${entry%.*}
  model=$(basename "$dir")
  # shellcheck disable=SC2046  # view's words are separate arguments
  "$TESSERA" render "$dir$entry" --quiet --width 320 --height 240 $(view "$name") \
    -o "$tmp/$name.exr" --png "$tmp/$name.png"
  cp "$tmp/$name.png" "$out/gltf-$name.png"
  # shellcheck disable=SC2046
  stops=$("$TESSERA" render "$dir$entry" --width 320 --height 240 $(view "$name") \
    --exposure auto -o "$tmp/$name.auto.exr" --png "$tmp/$name.auto.png" 2>&1 |
    sed -n 's/^exposure auto: \(.*\) stops$/\1/p')
  set -- "$@" -label "$model" "$tmp/$name.png" \
    -label "$model, --exposure auto ($stops)" "$tmp/$name.auto.png"
done

montage "$@" -tile 4x -geometry +6+6 -background '#1e1e1e' -fill '#e0e0e0' \
  -font DejaVu-Sans -pointsize 14 -depth 8 PNG24:docs/contact-sheet.png
echo "wrote $out/*.png and docs/contact-sheet.png"
