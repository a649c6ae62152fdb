#!/usr/bin/env bash
# Style gates (docs/development.md):
#   --format          clang-format --dry-run on every C/C++ file in git (the suite runs this too)
#   --fix-format      rewrite those files in place
#   --tidy [REV]      clang-tidy (.clang-tidy) on the .cpp files changed since REV (default HEAD~1),
#                     with the compile database of --build DIR (default build)
#   --tidy-all        clang-tidy on every .cpp in the compile database (about 30 CPU-seconds per
#                     file on a 2-core VM: hours, not for CI)
#   --function-size   no function in non-test code above 120 lines beyond deploy/function_size_allow.txt
#                     (deploy/function_size.py; the suite runs this too)
# With no option: --format. Exit 1 when a file is not formatted or clang-tidy warns.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=format; rev=HEAD~1; build=build
while [ $# -gt 0 ]; do
  case "$1" in
    --format) mode=format; shift ;;
    --fix-format) mode=fix; shift ;;
    --tidy) mode=tidy; shift; if [ $# -gt 0 ] && [[ $1 != --* ]]; then rev=$1; shift; fi ;;
    --tidy-all) mode=tidy-all; shift ;;
    --function-size) mode=function-size; shift ;;
    --build) build=$2; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "lint: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
if [ $mode = function-size ]; then
  command -v python3 >/dev/null || { echo "lint: python3 not found (apt-get install python3)" >&2; exit 2; }
  exec python3 deploy/function_size.py --limit 120 --allow deploy/function_size_allow.txt .
fi
command -v clang-format >/dev/null || { echo "lint: clang-format not found (apt-get install clang-format)" >&2; exit 2; }

sources() { git ls-files '*.c' '*.h' '*.cpp' '*.hpp'; }

case $mode in
  format)
    bad=0; n=0
    while read -r f; do
      n=$((n + 1))
      if ! clang-format --style=file --dry-run -Werror "$f" >/dev/null 2>&1; then
        echo "lint: not formatted: $f (deploy/lint.sh --fix-format)"; bad=$((bad + 1))
      fi
    done < <(sources)
    echo "lint: clang-format: $bad of $n files not formatted"
    [ "$bad" -eq 0 ] ;;
  fix)
    sources | xargs clang-format --style=file -i
    echo "lint: formatted $(sources | wc -l) files" ;;
  tidy|tidy-all)
    command -v clang-tidy >/dev/null || { echo "lint: clang-tidy not found (apt-get install clang-tidy)" >&2; exit 2; }
    [ -f "$build/compile_commands.json" ] || { echo "lint: $build/compile_commands.json missing (configure first)" >&2; exit 2; }
    if [ $mode = tidy ]; then
      mapfile -t files < <(git diff --name-only --diff-filter=ACMR "$rev" -- '*.cpp' | while read -r f; do
        grep -q "\"file\": \"$PWD/$f\"" "$build/compile_commands.json" && echo "$f"; done)
    else
      mapfile -t files < <(python3 -c 'import json,sys; print("\n".join(sorted({e["file"] for e in json.load(open(sys.argv[1]))})))' "$build/compile_commands.json" | grep -v "/$build/")
    fi
    warned=0
    for f in "${files[@]}"; do
      out=$(clang-tidy -p "$build" --quiet "$f" 2>/dev/null | grep -E "(warning|error):" || true)
      if [ -n "$out" ]; then echo "$out"; warned=$((warned + 1)); fi
    done
    echo "lint: clang-tidy: $warned of ${#files[@]} files with findings"
    [ "$warned" -eq 0 ] ;;
esac
