#!/bin/sh
# Every dynamics kernel of the reference model (each kernel that reads theta), double and float,
# on both bases, compiled twice as the build compiles generated code (cc -O3 -std=gnu99 -fPIC):
# generic x86-64 only and with the AVX clone (ARS_AVX_CLONE's target_clones); then both timed
# side by side in one process (avx_clone_compare.cpp), which prints each kernel's time with the
# clone over its generic time. The data behind which kernels the generator clones
# (docs/kernels.md, "The AVX clone").
#
#   benchmarks/avx_clone_compare.sh [--build-only DIR] [BUILD_DIR] [--benchmark_... options]
#
# BUILD_DIR (default build) has bin/ars-gen; the scratch files go to a fresh temporary folder,
# or with --build-only to DIR, where DIR/compare is left to run later (nothing is timed then).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
keep=
if [ "${1:-}" = --build-only ]; then
  [ $# -ge 2 ] || { echo "avx_clone_compare.sh: --build-only needs a folder" >&2; exit 2; }
  keep=$2
  shift 2
fi
build=build
case "${1:-}" in --*|"") ;; *) build=$1; shift ;; esac
gen="$build/bin/ars-gen"
[ -x "$gen" ] || { echo "avx_clone_compare.sh: $gen not found (build the target ars-gen)" >&2; exit 2; }
if [ -n "$keep" ]; then
  mkdir -p "$keep"
  work=$(cd "$keep" && pwd)
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
"$gen" "$root/models/reference.yaml" --float --quiet --out "$work/ref"
"$gen" "$root/models/reference_quat.yaml" --float --quiet --out "$work/quat"
for f in ref/reference ref/reference_float quat/reference_quat quat/reference_quat_float; do
  b=$(basename $f)
  for v in g c; do
    # ARS_AVX_CLONE before every kernel that reads theta and lacks it; the symbols renamed
    # apart (ars_g_..., ars_c_...).
    awk '/^(void|int) ars_[a-z_]+\(const (double|float)\* theta,/ && prev != "ARS_AVX_CLONE" {
           print "ARS_AVX_CLONE" }
         { print; prev = $0 }' "$work/$f.c" | sed "s/ars_reference/ars_${v}_reference/g" \
      >"$work/${v}_$b.c"
  done
  cc -I"$work/$(dirname $f)" -I"$root/generated/abi" -O3 -DNDEBUG -fPIC -std=gnu99 \
    -DARS_AVX_CLONE= -c "$work/g_$b.c" -o "$work/g_$b.o"
  cc -I"$work/$(dirname $f)" -I"$root/generated/abi" -O3 -DNDEBUG -fPIC -std=gnu99 \
    '-DARS_AVX_CLONE=__attribute__((target_clones("avx", "default")))' \
    -c "$work/c_$b.c" -o "$work/c_$b.o"
done
c++ -O2 -std=c++20 -I"$root/generated/abi" "$here/avx_clone_compare.cpp" "$work"/g_*.o \
  "$work"/c_*.o -lbenchmark -lpthread -lm -o "$work/compare"
if [ -n "$keep" ]; then
  echo "built $work/compare"
else
  "$work/compare" "$@"
fi
