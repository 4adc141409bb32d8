#!/usr/bin/env bash
# A consumer of an installed libenvmap through pkg-config alone (scripts/test-install):
#   tests/consumer/pkgconfig.sh PREFIX OUT_BINARY
# A shared libenvmap is found at run time through the RPATH given here; a static one needs
# `pkg-config --static` for its private back-ends.
set -euo pipefail
prefix=$1 out=$2
here=$(cd "$(dirname "$0")" && pwd)
pcdir=$(dirname "$(find "$prefix" -name envmap.pc -path '*/pkgconfig/*' | head -n1)")
export PKG_CONFIG_PATH=$pcdir${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}
libdir=$(pkg-config --variable=libdir envmap)
static=()
if [[ ! -e $libdir/libenvmap.so ]]; then static=(--static); fi
# shellcheck disable=SC2046
c++ -std=c++20 -O1 "$here/consumer.cpp" -o "$out" $(pkg-config --cflags --libs "${static[@]}" envmap) \
    -Wl,-rpath,"$libdir"
