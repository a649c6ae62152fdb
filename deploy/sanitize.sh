#!/usr/bin/env bash
# The suite under a sanitizer, in its own build folder (not the default suite: the whole tree
# sanitized takes well over an hour to build on a 2-core VM, and runs 2-10x slower).
#   deploy/sanitize.sh --asan [ctest args]   AddressSanitizer + UndefinedBehaviorSanitizer, build-asan/
#   deploy/sanitize.sh --tsan [ctest args]   ThreadSanitizer, build-tsan/
# Without ctest args it runs the unit tests (-L unit): the integration tests time real 1 kHz
# sessions, which a sanitized build cannot keep. Pass e.g. `-R Recorder` or `-L integration` to
# choose others. Optimised (-O1) so the loops run at all; halts on the first report.
# TARGETS="test_node_tick_loop test_monitor" builds only those targets (and what they need) first.
# ThreadSanitizer sees only what is compiled with it: Fast DDS and Cyclone DDS from Debian are not,
# so reports inside their own threads are suppressed by deploy/tsan.supp (docs/development.md).
set -euo pipefail
cd "$(dirname "$0")/.."
kind=""
case "${1:-}" in
  --asan) kind=asan; shift ;;
  --tsan) kind=tsan; shift ;;
  -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) echo "sanitize: first argument must be --asan or --tsan (see --help)" >&2; exit 2 ;;
esac
bash deploy/install-deps.sh
if [ "$kind" = asan ]; then
  flags="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
  # new_delete_type_mismatch=0: Debian's Fast DDS 2.9 allocates a 64-byte object in
  # StatisticsReaderImpl and deletes it as a 56-byte one in ~RTPSReader, both inside the library,
  # whenever a participant with a reader is destroyed (docs/development.md). ASan cannot suppress
  # it per library; the project's own sized deletes are then not checked either.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=1:new_delete_type_mismatch=0}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
else
  flags="-O1 -g -fsanitize=thread -fno-omit-frame-pointer"
  export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/deploy/tsan.supp}
fi
# GCC 12's flow warnings see the sanitizers' instrumentation: -Warray-bounds fires on a plain
# vector::insert of a 4-byte array (emulators/src/natnet_writer.cpp) under -fsanitize=thread -O1
# and nowhere else. Still printed, not fatal here; the normal build keeps them errors.
flags="$flags -Wno-error=array-bounds -Wno-error=stringop-overflow"
BUILD_DIR=${BUILD_DIR:-build-$kind}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=None -DTELEOP_WARNINGS_AS_ERRORS=ON \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="${flags#-O1 -g }" -DCMAKE_SHARED_LINKER_FLAGS="${flags#-O1 -g }"
if [ -n "${TARGETS:-}" ]; then
  # shellcheck disable=SC2086  # a list of target names
  cmake --build "$BUILD_DIR" --parallel "$(nproc)" --target $TARGETS
else
  cmake --build "$BUILD_DIR" --parallel "$(nproc)"
fi
cd "$BUILD_DIR"
if [ $# -eq 0 ]; then set -- -L unit; fi
ctest --output-on-failure --timeout 900 "$@"
