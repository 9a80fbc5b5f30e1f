#!/usr/bin/env bash
# Makes the pictures of docs/gallery.md: for each material preset of `lvst gen`, a ray-traced
# capture window, the LVST fitted to it with lvst fit's defaults, a tileable material
# synthesized from the fit, and that material drawn on meshes by `lvst render`; plus one sheet
# of `lvst demo` (captured against LVST images at held-out directions).
#
# Usage: docs/images/make_gallery.sh [LVST] [WORK]
#   LVST  the lvst command (default: build/bin/lvst)
#   WORK  a scratch folder for data sets and materials (default: a new temporary folder); a
#         WORK of an earlier run keeps its fitted and synthesized materials (delete a preset's
#         folder there to redo it), so changing only the pictures takes seconds
# Needs oiiotool (Debian: openimageio-tools, which the build needs anyway). About 6 minutes on
# 2 cores; every command is printed before it runs. Writes docs/images/gallery/*.png.
set -euo pipefail
cd "$(dirname "$0")/../.."

LVST="${1:-build/bin/lvst}"
WORK="${2:-$(mktemp -d -t lvst-gallery.XXXXXX)}"
OUT=docs/images/gallery
SIZE=48          # capture window in texels: small enough for a fit in under a minute
TILE=96          # synthesized tileable material, texels
PX=300           # rendered pixels per side, halved afterwards (supersampling: the layers
HALF=150         # are not mipmapped, and MSAA does not filter a fragment-shaded effect)

if [ ! -x "$LVST" ]; then
  echo "make_gallery: $LVST: no such program (build first, or pass the lvst command)" >&2
  exit 1
fi
command -v oiiotool > /dev/null || { echo "make_gallery: oiiotool not found" >&2; exit 1; }
mkdir -p "$WORK" "$OUT"

run() {
  echo "+ $*" >&2
  "$@"
}

# render MATERIAL NAME ARGS...: one picture at PX, box-filtered down to HALF.
render() {
  local material=$1 name=$2
  shift 2
  run "$LVST" -q render "$material" -o "$WORK/$name-full.png" --size ${PX}x${PX} "$@"
  run oiiotool "$WORK/$name-full.png" --resize ${HALF}x${HALF} -o "$WORK/$name.png"
}

for preset in carpet pebbles weave pile stalks; do
  dir="$WORK/$preset"
  if [ -f "$dir/tile.lvst/material.json" ]; then
    echo "make_gallery: $dir/tile.lvst exists; keeping its fit" >&2
  else
    mkdir -p "$dir"  # lvst creates no folders: an output's parent must exist
    run "$LVST" -q gen "$preset" --size $SIZE -o "$dir/btf"
    run "$LVST" -q fit "$dir/btf" -o "$dir/fit.lvst"
    run "$LVST" -q synth "$dir/fit.lvst" -o "$dir/tile.lvst" --size $TILE --tileable --seed 1
  fi
  # Left to right: the plain diffuse texture (the baseline) and parallax layers + fins on the
  # sphere, shells on a cylinder, parallax layers + fins on a torus.
  render "$dir/tile.lvst" "$preset-diffuse" --mesh sphere --mode diffuse --camera 60,-90,3
  render "$dir/tile.lvst" "$preset-parallax" --mesh sphere --mode parallax --fins \
    --camera 60,-90,3
  render "$dir/tile.lvst" "$preset-shells" --mesh cylinder --mode shells --camera 70,-90,3
  render "$dir/tile.lvst" "$preset-torus" --mesh torus --mode parallax --fins \
    --camera 55,-70,2.6
  run oiiotool "$WORK/$preset-diffuse.png" "$WORK/$preset-parallax.png" \
    "$WORK/$preset-shells.png" "$WORK/$preset-torus.png" --mosaic:pad=4 4x1 \
    -o "$OUT/$preset.png"
done

# The demo's sheet of held-out directions (directions the fit never saw), on a small window.
if [ ! -f "$WORK/demo/sheet-held-out.png" ]; then
  run "$LVST" -q demo --preset carpet --size 32 -o "$WORK/demo"
fi
run oiiotool "$WORK/demo/sheet-held-out.png" -o "$OUT/demo-carpet-held-out.png"

ls -l "$OUT" >&2
echo "make_gallery: done; scratch files in $WORK" >&2
