#!/usr/bin/env bash
# Builds the browser viewer into BUILD_DIR/viewer (docs/viewer.md):
#
#   bash apps/viewer/build.sh [BUILD_DIR]        (default: build, relative to the repository)
#
# Installs the pinned npm packages of apps/viewer/package-lock.json with `npm ci` into
# BUILD_DIR/viewer-node/ (only when the lock file changed since the last run; npm's cache
# makes a rerun work offline), then copies index.html, viewer.js, viewer.css and the
# three.js module files the page imports into BUILD_DIR/viewer/. The page needs no network:
# its import map points at vendor/three/. Serve it with
#   python3 -m http.server -d BUILD_DIR/viewer 8000
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build_dir="${1:-build}"
[[ "$build_dir" = /* ]] || build_dir="$root/$build_dir"

command -v npm >/dev/null 2>&1 || { echo "viewer/build.sh: npm not found (scripts/debian-packages-viewer.txt)" >&2; exit 2; }

node_dir="$build_dir/viewer-node"
out="$build_dir/viewer"
mkdir -p "$node_dir" "$out"

if ! cmp -s "$here/package-lock.json" "$node_dir/package-lock.json" ||
   ! cmp -s "$here/package.json" "$node_dir/package.json" ||
   [[ ! -d "$node_dir/node_modules/three" ]]; then
  cp "$here/package.json" "$here/package-lock.json" "$node_dir/"
  (cd "$node_dir" && npm ci --prefer-offline --no-audit --no-fund --loglevel=error)
fi

three="$node_dir/node_modules/three"
vendor="$out/vendor/three"
rm -rf "$vendor"
mkdir -p "$vendor/addons/loaders" "$vendor/addons/controls" "$vendor/addons/utils"
cp "$three/build/three.module.js" "$three/build/three.core.js" "$three/LICENSE" "$vendor/"
cp "$three/examples/jsm/loaders/GLTFLoader.js" "$vendor/addons/loaders/"
cp "$three/examples/jsm/controls/OrbitControls.js" "$vendor/addons/controls/"
# GLTFLoader imports these two.
cp "$three/examples/jsm/utils/BufferGeometryUtils.js" "$three/examples/jsm/utils/SkeletonUtils.js" "$vendor/addons/utils/"
cp "$here/src/index.html" "$here/src/viewer.js" "$here/src/viewer.css" "$out/"
# The browser test imports puppeteer-core from viewer-node/node_modules, so it runs from there.
mkdir -p "$node_dir/test"
cp "$here/test/viewer_test.mjs" "$here/test/placeholder_glb.mjs" "$node_dir/test/"
echo "viewer: $out (three $(node -p "require('$three/package.json').version" 2>/dev/null || echo '?'))"
