#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/) with clang into build-fuzz/ and runs each for a bounded
# time over its seed corpus (fuzz/corpus/<reader>/); fails on any finding (crash, sanitizer report,
# oracle abort, timeout, huge allocation). Exits 77 (skipped) when clang/libFuzzer is missing.
#   scripts/fuzz.sh                      every reader, 20 s each
#   scripts/fuzz.sh --seconds 600 ply    one reader, 10 minutes
#   scripts/fuzz.sh --smoke              CI: 10 s each, new inputs kept in a temporary folder
# New interesting inputs go to fuzz/corpus-work/<reader>/ (git-ignored); findings to
# build-fuzz/artifacts/.
set -euo pipefail
cd "$(dirname "$0")/.."

SECONDS_EACH=20
SMOKE=0
READERS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECONDS_EACH=$2; shift 2 ;;
    --smoke) SMOKE=1; SECONDS_EACH=10; shift ;;
    -h | --help) sed -n '2,10p' "$0"; exit 0 ;;
    obj | ply | off | stl | normals) READERS+=("$1"); shift ;;
    *) echo "fuzz.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ ${#READERS[@]} -eq 0 ] && READERS=(obj ply off stl normals)

CXX_BIN=${CXX_FUZZ:-clang++}
if ! command -v "$CXX_BIN" >/dev/null 2>&1; then
  echo "fuzz.sh: $CXX_BIN not found: skipping the fuzzers (install clang and libclang-rt-14-dev)"
  exit 77
fi
# libFuzzer itself ships in clang's runtime package; a compiler without it cannot link -fsanitize=fuzzer.
probe=$(mktemp -d)
trap 'rm -rf "$probe"' EXIT
printf '#include <cstdint>\n#include <cstddef>\nextern "C" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }\n' \
  >"$probe/p.cpp"
if ! "$CXX_BIN" -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" >/dev/null 2>&1; then
  echo "fuzz.sh: $CXX_BIN cannot link -fsanitize=fuzzer: skipping the fuzzers (install libclang-rt-14-dev)"
  exit 77
fi

BUILD=${RGNF_FUZZ_BUILD:-build-fuzz}
GEN=()
command -v ninja >/dev/null && GEN=(-G Ninja)
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  CC=${CC_FUZZ:-clang} CXX=$CXX_BIN cmake -S fuzz -B "$BUILD" "${GEN[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$BUILD" --parallel "$(nproc)" >/dev/null

mkdir -p "$BUILD/artifacts"
status=0
for r in "${READERS[@]}"; do
  if [ "$SMOKE" -eq 1 ]; then
    work="$probe/corpus-$r"
  else
    work="fuzz/corpus-work/$r"
  fi
  mkdir -p "$work"
  log="$BUILD/fuzz_$r.log"
  # -malloc_limit_mb: inputs are at most 64 KiB, so any allocation above 256 MiB is a bug.
  if "$BUILD/fuzz_$r" "$work" "fuzz/corpus/$r" -max_total_time="$SECONDS_EACH" -max_len=65536 -timeout=10 \
    -rss_limit_mb=2048 -malloc_limit_mb=256 -print_final_stats=1 \
    -artifact_prefix="$BUILD/artifacts/$r-" >"$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    echo "fuzz_$r: ${SECONDS_EACH}s, $runs runs, no findings"
  else
    echo "fuzz_$r: FINDING (log: $log)"
    grep -E 'ERROR|fuzz oracle|SUMMARY|Test unit written' "$log" | head -n 8 || tail -n 20 "$log"
    status=1
  fi
done
exit $status
