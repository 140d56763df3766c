#!/usr/bin/env bash
# Installs every Debian 12 package Ictinus needs (idempotent) and fetches the
# real test data (Debian packages libcgal-demo and blender-data) into a git-ignored cache.
#
#   scripts/setup.sh            packages + data
#   scripts/setup.sh --no-data  packages only
#
# Environment: ICTINUS_DATA_DIR overrides the cache folder (default: .cache/data
# in the repository root).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
data_dir="${ICTINUS_DATA_DIR:-$root/.cache/data}"
want_data=1
for arg in "$@"; do
  case "$arg" in
    --no-data) want_data=0 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$arg' (try --help)" >&2; exit 1 ;;
  esac
done

# One line per purpose, so a reader sees why each package is here.
packages=(
  build-essential cmake ninja-build pkg-config git          # toolchain
  libglm-dev                                                 # math
  libtinygltf-dev nlohmann-json3-dev                         # glTF IO, JSON (reports, job lists)
  libmeshoptimizer-dev                                       # vertex-cache order (pb_geometry)
  libeigen3-dev                                              # sparse solvers (pb_texture charts)
  libembree-dev                                              # ray casts (shlight AO, bent normals)
  libzstd-dev libxxhash-dev                                  # package compression, checksums (streaming)
  clang libclang-rt-14-dev                                   # libFuzzer target of the package reader
  libopenexr-dev                                             # EXR (DWAB) images
  libopencv-dev                                              # PNG/JPEG/HDR IO, video capture, optic flow
  libepoxy-dev libegl-dev libgl-dev libglfw3-dev             # GL loading, EGL, windows
  libgl1-mesa-dri libegl-mesa0 libglx-mesa0                  # Mesa llvmpipe for headless GL
  glslang-tools                                              # shader check (GLSL -> SPIR-V)
  libimgui-dev libcli11-dev                                  # HUD, command-line options
  libgtest-dev libbenchmark-dev                              # tests, benchmarks
  ffmpeg                                                     # OpenCV VideoWriter back end for .mp4
  slurm-wlm munge                                            # one-node Slurm cluster of the --slurm tests
)

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup.sh: not root and no sudo: cannot install packages" >&2; exit 1; }
  sudo_cmd=(sudo)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup.sh: installing ${#missing[@]} packages: ${missing[*]}"
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup.sh: all ${#packages[@]} packages present"
fi

((want_data)) || exit 0

# Real data. Research-use meshes: fetched here, never committed.
# unpack_deb PACKAGE DEST: downloads PACKAGE's .deb and unpacks it under DEST/root.
unpack_deb() {
  rm -rf "$2"; mkdir -p "$2"
  # A stale package list (packages present, lists never fetched) is refreshed once.
  (cd "$2" && { apt-get download -qq "$1" 2>/dev/null || { "${sudo_cmd[@]}" apt-get update -qq && apt-get download -qq "$1"; }; } &&
    dpkg-deb -x ./*.deb root) || { echo "setup.sh: could not download $1 (apt-get download $1)" >&2; exit 1; }
}

meshes="$data_dir/meshes"
if [[ ! -f "$meshes/.done" ]]; then
  echo "setup.sh: fetching meshes (libcgal-demo) into $meshes"
  unpack_deb libcgal-demo "$data_dir/tmp"
  mkdir -p "$meshes"
  tar -xzf "$data_dir/tmp/root/usr/share/doc/libcgal-dev/data.tar.gz" -C "$meshes" --strip-components=2 \
    data/meshes/bunny00.off data/meshes/refined_elephant.off data/meshes/fandisk_large.off \
    data/meshes/ChineseDragon-10kv.off data/meshes/lion-head.off
  rm -rf "$data_dir/tmp"
  touch "$meshes/.done"
fi

skies="$data_dir/skies"
if [[ ! -f "$skies/.done" ]]; then
  echo "setup.sh: fetching HDR skies (blender-data) into $skies"
  unpack_deb blender-data "$data_dir/tmp"
  mkdir -p "$skies"
  cp "$data_dir/tmp/root/usr/share/blender/datafiles/studiolights/world/"*.exr "$skies/"
  rm -rf "$data_dir/tmp"
  touch "$skies/.done"
fi
echo "setup.sh: data in $data_dir (meshes/, skies/)"
