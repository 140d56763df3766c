#!/usr/bin/env bash
# A self-contained bundle for a GPU machine that has none of this project's build (a
# CUDA image: no Debian libraries, no network, at most 64 MiB carried): the timing
# program parthenon_gpu_timing (the streamed renderer against brute force, headless
# EGL), the libraries it needs beyond glibc, the shaders, a small prepared package and
# run.sh, which says first whether an NVIDIA EGL device is usable there and then
# prints the A/B table at 1920x1080. Then runs the bundle here (llvmpipe), so that it
# works the first time.
#
#   tests/bench/parthenon/gpu_bundle.sh [BUILD_DIR] [OUT_DIR] [TRIANGLES | PACKAGE.ipb]
#
# BUILD_DIR (default build/release) must be configured with -DICTINUS_BUILD_BENCHMARKS=ON;
# the targets parthenon_gpu_timing and parthenon_demo are built here. OUT_DIR (default
# BUILD_DIR/gpu_bundle) is replaced. The package: a .ipb, or the generated Parthenon at
# TRIANGLES (default 300000), untextured, prepared by parthenon_demo. On the GPU machine:
#   bash OUT_DIR/run.sh [FRAMES] [SIZE]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="$(cd "${1:-$root/build/release}" && pwd)"
out="${2:-$build/gpu_bundle}"
scene="${3:-300000}"
limit=$((64 * 1024 * 1024))
say() { echo "gpu_bundle: $*"; }
die() { echo "gpu_bundle: $*" >&2; exit 1; }

[[ -f "$build/CMakeCache.txt" ]] || die "$build: not a CMake build folder"
grep -q '^ICTINUS_BUILD_BENCHMARKS:BOOL=ON' "$build/CMakeCache.txt" ||
  die "$build: configure it with -DICTINUS_BUILD_BENCHMARKS=ON"
cmake --build "$build" --target parthenon_gpu_timing parthenon_demo >/dev/null ||
  die "building parthenon_gpu_timing and parthenon_demo in $build failed"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
staging="$work/bundle"
mkdir -p "$staging/bin" "$staging/lib" "$staging/share/ictinus"

# The package.
if [[ "$scene" == *.ipb ]]; then
  [[ -r "$scene" ]] || die "$scene: cannot read the package"
  cp "$scene" "$staging/scene.ipb"
else
  [[ "$scene" =~ ^[0-9]+$ ]] || die "$scene: expected a triangle count or a .ipb package"
  say "preparing the generated Parthenon at $scene triangles, untextured"
  "$build/bin/parthenon_demo" --headless --triangles "$scene" --no-textures --no-statues --cache "$work/cache" \
    --frames 1 --size 64x36 >/dev/null 2>"$work/prepare.log" || { cat "$work/prepare.log" >&2; die "preparing the scene failed"; }
  package="$(find "$work/cache" -name scene.ipb | head -1)"
  [[ -n "$package" ]] || die "parthenon_demo left no scene.ipb under $work/cache"
  cp "$package" "$staging/scene.ipb"
fi

# The program, stripped, and every library it loads but glibc's own (the GPU machine
# has its own C library; the rest of ours it has not). glvnd's libEGL/libOpenGL come
# along: they load the machine's vendor driver (NVIDIA's there, Mesa's here). The C++
# runtime goes to lib/cxx, used only where the machine's own is too old (ours needs
# Debian 12's glibc).
mkdir -p "$staging/lib/cxx"
cp "$build/bin/parthenon_gpu_timing" "$staging/bin/"
strip --strip-unneeded "$staging/bin/parthenon_gpu_timing"
is_glibc() { [[ "$1" =~ ^(linux-vdso|ld-linux|libc|libm|libdl|libpthread|librt|libresolv|libutil)[.-] ]]; }
copy_deps() {
  ldd "$1" | awk '$3 ~ /^\// {print $1, $3}' | while read -r name path; do
    is_glibc "$name" && continue
    local into="$staging/lib"
    [[ "$name" =~ ^(libstdc\+\+|libgcc_s)[.] ]] && into="$staging/lib/cxx"
    [[ -e "$into/$name" ]] || cp -L "$path" "$into/$name"
  done
}
copy_deps "$build/bin/parthenon_gpu_timing"
for lib in libEGL.so.1 libGLdispatch.so.0 libOpenGL.so.0; do
  path="$(ldconfig -p | awk -v n="$lib" '$1 == n {print $NF; exit}')"
  [[ -n "$path" ]] || die "$lib not found (libglvnd: apt-get install libegl1 libopengl0)"
  cp -L "$path" "$staging/lib/$lib"
  copy_deps "$path"
done
cp -r "$root/shaders" "$staging/share/ictinus/shaders"
# The newest symbol versions needed: glibc by everything but the C++ runtime, glibc by
# our C++ runtime, and the C++ runtime by the program and the libraries.
newest() { objdump -T "$@" 2>/dev/null | grep -o "${pattern}[0-9.]*" | sort -uV | tail -1; }
pattern=GLIBC_ glibc_needed="$(newest "$staging/bin/parthenon_gpu_timing" "$staging"/lib/*.so*)"
pattern=GLIBC_ glibc_cxx="$(newest "$staging"/lib/cxx/*)"
pattern=GLIBCXX_ glibcxx_needed="$(newest "$staging/bin/parthenon_gpu_timing" "$staging"/lib/*.so*)"
printf '%s\n' "${glibc_needed#GLIBC_}" "${glibc_cxx#GLIBC_}" "$glibcxx_needed" >"$staging/NEEDS"

cat >"$staging/run.sh" <<'RUN'
#!/usr/bin/env bash
# Runs the bundle: says whether an NVIDIA EGL device is usable, then the A/B table.
#   bash run.sh [FRAMES (24)] [SIZE (1920x1080)]
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
frames="${1:-24}"
size="${2:-1920x1080}"
export LD_LIBRARY_PATH="$here/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export ICTINUS_SHADER_DIR="$here/share/ictinus/shaders"
# NEEDS: glibc for the bundle, glibc for its C++ runtime, the C++ runtime's version.
{ read -r need; read -r need_cxx; read -r glibcxx; } <"$here/NEEDS"
at_least() { [[ "$(printf '%s\n%s\n' "$2" "$1" | sort -V | head -1)" == "$2" ]]; }
have="$(ldd --version 2>/dev/null | head -1 | grep -o '[0-9]*\.[0-9]*$')"
system_cxx="$(ldconfig -p 2>/dev/null | awk '$1 == "libstdc++.so.6" {print $NF; exit}')"
if [[ -n "$system_cxx" ]] && grep -qa "$glibcxx" "$system_cxx"; then
  echo "run.sh: the C++ runtime: this machine's ($system_cxx has $glibcxx)"
else
  export LD_LIBRARY_PATH="$here/lib/cxx:$LD_LIBRARY_PATH"
  need="$(printf '%s\n%s\n' "$need" "$need_cxx" | sort -V | tail -1)"
  echo "run.sh: the C++ runtime: the bundle's"
fi
if [[ -n "$have" ]] && ! at_least "$have" "$need"; then
  echo "run.sh: this machine's glibc is $have; the bundle needs $need" >&2
  exit 1
fi
# glvnd finds a vendor's EGL through a JSON file: the system's, else the NVIDIA
# container runtime's under /usr/local/nvidia, else one written here for the driver's
# library where the image has the driver but no such file.
if ! grep -qsl nvidia /usr/share/glvnd/egl_vendor.d/*.json /etc/glvnd/egl_vendor.d/*.json; then
  runtime_json=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
  if [[ -e "$runtime_json" ]]; then
    export __EGL_VENDOR_LIBRARY_FILENAMES="$runtime_json"
  else
    nvidia_egl="$(ldconfig -p 2>/dev/null | awk '$1 == "libEGL_nvidia.so.0" {print $NF; exit}')"
    for dir in /usr/lib/x86_64-linux-gnu /usr/lib64 /usr/lib /usr/local/nvidia/lib64 /usr/local/nvidia/lib; do
      [[ -z "$nvidia_egl" && -e "$dir/libEGL_nvidia.so.0" ]] && nvidia_egl="$dir/libEGL_nvidia.so.0"
    done
    if [[ -n "$nvidia_egl" ]]; then
      printf '{"file_format_version": "1.0.0", "ICD": {"library_path": "%s"}}\n' "$nvidia_egl" >"$here/10_nvidia.json"
      export __EGL_VENDOR_LIBRARY_FILENAMES="$here/10_nvidia.json"
    fi
  fi
fi
command -v nvidia-smi >/dev/null && nvidia-smi -L
"$here/bin/parthenon_gpu_timing" --probe
case $? in
  0) echo "NVIDIA EGL device: usable; the table below is the GPU's" ;;
  3) echo "no NVIDIA EGL device: the table below is of the renderer above" ;;
  *) echo "run.sh: no OpenGL 4.5 context through EGL here" >&2; exit 1 ;;
esac
exec "$here/bin/parthenon_gpu_timing" "$here/scene.ipb" --frames "$frames" --size "$size"
RUN
chmod +x "$staging/run.sh"

bytes="$(du -sb "$staging" | cut -f1)"
((bytes < limit)) || die "the bundle is $((bytes / 1048576)) MiB, over 64 MiB: give a smaller scene"
rm -rf "$out"
mkdir -p "$(dirname "$out")"
mv "$staging" "$out"
say "$out: $(du -sh "$out" | cut -f1) (needs glibc ${glibc_needed#GLIBC_}, or ${glibc_cxx#GLIBC_} without a C++ runtime of $glibcxx_needed), run: bash $out/run.sh"

# Here, once, the way the GPU machine will run it (a short run: llvmpipe is slow at 1920x1080).
say "trying it here"
env -i PATH="$PATH" HOME="${HOME:-/tmp}" bash "$out/run.sh" "${GPU_BUNDLE_TRY_FRAMES:-3}"
