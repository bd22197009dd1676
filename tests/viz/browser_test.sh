#!/usr/bin/env bash
# browser_test.sh REODESIC OUT_DIR VIEWER_BUILT: renders HTML reports headless in Chromium and checks
# that the screenshots are not blank (both views drawn). The screenshots stay in OUT_DIR for a look.
# Exit 77 (skipped) without /usr/bin/chromium or python3, or when the viewer was not built.
set -euo pipefail
reodesic=$1 out=$2 viewer_built=$3
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ ! -x /usr/bin/chromium ]]; then echo "skipped: /usr/bin/chromium not found"; exit 77; fi
if ! command -v python3 >/dev/null; then echo "skipped: python3 not found"; exit 77; fi
if [[ $viewer_built != ON ]]; then echo "skipped: the HTML viewer was not built (no node/npm)"; exit 77; fi

rm -rf "$out" && mkdir -p "$out"
cd "$out"
# The procedural figure (1,330 vertices): rest pose -> bent pose, and its identity truth.
"$reodesic" demo --write set --resolution 1 >demo.log
"$reodesic" match set/meshes/figure_pose0.off set/meshes/figure_pose1.off -o map.txt --html match.html \
  --ply-out ply -q
"$reodesic" eval set/meshes/figure_pose1.off map.txt set/truth/figure_pose0__figure_pose1.txt \
  --html eval.html --source set/meshes/figure_pose0.off >eval.log
for f in match.html eval.html ply/source.ply ply/target.ply; do
  [[ -s $f ]] || { echo "FAIL: $f was not written"; exit 1; }
done
if grep -Eq '<script src|<link ' match.html; then echo "FAIL: the report loads external files"; exit 1; fi

shoot() {  # shoot URL PNG
  local profile
  profile=$(mktemp -d)
  timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --user-data-dir="$profile" \
    --use-gl=swiftshader --enable-unsafe-swiftshader --screenshot="$2" --window-size=1200,600 "$1" \
    >"$2.log" 2>&1 || true
  rm -rf "$profile"
  [[ -s $2 ]] || { echo "FAIL: no screenshot $2"; cat "$2.log"; exit 1; }
  python3 "$here/png_halves.py" "$2"
}
shoot "file://$out/match.html" match.png
shoot "file://$out/eval.html#error" eval-error.png
echo "screenshots: $out/match.png $out/eval-error.png"
