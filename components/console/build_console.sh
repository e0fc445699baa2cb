#!/usr/bin/env bash
# Bundles the operator console (web/) into OUT: console.js (esbuild: the page's modules with
# three, uPlot, @foxglove/ws-protocol and the omgidl decoder), index.html, console.css and
# uPlot's stylesheet, so that the bridge serves it offline. The npm packages are package.json's
# exact versions (package-lock.json), installed into NODE_DIR once per lock file.
# Usage: build_console.sh NODE_DIR OUT
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
node_dir="${1:?usage: build_console.sh NODE_DIR OUT}"
out="${2:?usage: build_console.sh NODE_DIR OUT}"
mkdir -p "$node_dir" "$out"
if ! { [[ -d "$node_dir/node_modules" ]] && cmp -s "$here/package-lock.json" "$node_dir/.installed-lock.json"; }; then
  cp "$here/package.json" "$here/package-lock.json" "$node_dir/"
  rm -f "$node_dir/.installed-lock.json"
  (cd "$node_dir" && npm ci --no-audit --no-fund --prefer-offline --loglevel=error)
  cp "$here/package-lock.json" "$node_dir/.installed-lock.json"
fi
# The sources are bundled from a copy beside node_modules, so that imports resolve there.
rm -rf "$node_dir/web"
cp -r "$here/web" "$node_dir/web"
"$node_dir/node_modules/.bin/esbuild" "$node_dir/web/src/main.js" --bundle --minify --sourcemap \
  --target=es2020 --format=iife --log-level=warning --outfile="$out/console.js"
cp "$here/web/index.html" "$here/web/console.css" "$out/"
cp "$node_dir/node_modules/uplot/dist/uPlot.min.css" "$out/uplot.css"
