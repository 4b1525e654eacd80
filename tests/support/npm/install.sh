#!/usr/bin/env bash
# The tests' npm packages (package.json beside this script), installed once
# into a cache folder keyed by package-lock.json, outside the work tree:
#   install.sh            install them (idempotent; scripts/setup runs it)
#   install.sh --prefix   print the folder whose node_modules holds them, or
#                         exit 4 (the tests' "skipped") when they are not installed
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cache_root="${INSPECTION_MAV_CACHE:-/var/cache/inspection-mav}"
key="$(sha256sum "$here/package-lock.json" | cut -c1-16)"
prefix="$cache_root/npm-tests-$key"
case "${1:-}" in
  --prefix)
    [ -f "$prefix/.complete" ] || { echo "the tests' npm packages are not installed in $prefix (scripts/setup installs them)" >&2; exit 4; }
    echo "$prefix"
    ;;
  "")
    [ -f "$prefix/.complete" ] && exit 0
    rm -rf "$prefix" && mkdir -p "$prefix"
    cp "$here/package.json" "$here/package-lock.json" "$prefix/"
    (cd "$prefix" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
    touch "$prefix/.complete"
    echo "setup: the tests' npm packages installed in $prefix"
    ;;
  *) echo "usage: install.sh [--prefix]" >&2; exit 2 ;;
esac
