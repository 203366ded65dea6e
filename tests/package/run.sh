#!/usr/bin/env bash
# The CMake package: install the build into a fresh prefix, build the consumer
# against it with find_package(cgdem), run it. Usage: run.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1; work=$2; here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$here" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/consumer" >/dev/null
"$work/consumer/consumer"
