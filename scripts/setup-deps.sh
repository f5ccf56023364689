#!/usr/bin/env bash
# setup-deps.sh: install every Debian package (and the pinned npm packages) that
# burnish's build, tests and benchmarks need. Idempotent: when everything is
# present it installs nothing and says so. Uses sudo when not root.
#
#   scripts/setup-deps.sh          # build + test dependencies
#   BURNISH_DEPS_QUIET=1 ...       # only print when something is installed
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

# Build tools and libraries (the project links each of these).
pkgs=(
  build-essential cmake ninja-build pkg-config clang libclang-rt-14-dev
  libtinygltf-dev nlohmann-json3-dev libstb-dev libdraco-dev libmeshoptimizer-dev
  libopenexr-dev libembree-dev libglfw3-dev libosmesa6-dev
  # tests: headless X for the GLFW backend, plots, third-party loaders
  xvfb xauth gnuplot-nox
)
# Node.js: the machines may carry a Node.js of their own (with npm); install
# Debian's only when neither node nor npm is on PATH.
command -v node >/dev/null 2>&1 || pkgs+=(nodejs)
command -v npm  >/dev/null 2>&1 || pkgs+=(npm)
# Optional extras named by later stages are appended from this file, one per
# line, so the list lives in one place.
if [ -f "$here/scripts/deps-extra.txt" ]; then
  while read -r p; do
    case "$p" in ''|\#*) ;; *) pkgs+=("$p") ;; esac
  done < "$here/scripts/deps-extra.txt"
fi

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  echo "setup-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  [ -n "${BURNISH_DEPS_QUIET:-}" ] || echo "setup-deps: all Debian packages present"
fi

# Pinned npm packages (ajv, gltf-validator, three, ...), installed from the
# lock file only when node_modules is missing or older than the lock.
if [ -f "$here/package-lock.json" ]; then
  if [ ! -d "$here/node_modules" ] || [ "$here/package-lock.json" -nt "$here/node_modules/.package-lock.json" ]; then
    echo "setup-deps: npm ci"
    (cd "$here" && npm ci --no-audit --no-fund --loglevel=error)
  fi
fi
