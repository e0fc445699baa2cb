#!/usr/bin/env bash
# Installs the interoperability test's npm packages (package.json / package-lock.json beside
# this script, exact versions) into DEST/node_modules. Does nothing if DEST already holds this
# exact lock file's install. Usage: npm_setup.sh DEST
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
dest="${1:?usage: npm_setup.sh DEST}"
mkdir -p "$dest"
if [[ -d "$dest/node_modules" ]] && cmp -s "$here/package-lock.json" "$dest/package-lock.json" \
   && cmp -s "$here/package-lock.json" "$dest/.installed-lock.json"; then
  echo "npm packages already installed in $dest"
  exit 0
fi
cp "$here/package.json" "$here/package-lock.json" "$dest/"
rm -f "$dest/.installed-lock.json"
(cd "$dest" && npm ci --no-audit --no-fund --prefer-offline --loglevel=error)
cp "$here/package-lock.json" "$dest/.installed-lock.json"
echo "npm packages installed in $dest"
