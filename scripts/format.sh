#!/usr/bin/env bash
# clang-format (Debian 12's clang-format 14, .clang-format at the root) over every C++ file of
# src/, include/, test/ and bench/ (not test/fixtures/).
#   scripts/format.sh                 format in place
#   scripts/format.sh --check [--junit FILE]
#                                     list the files that are not formatted; exit 1 if any;
#                                     FILE: the result as one JUnit test case (scripts/test.sh counts it)
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
check=0; junit=""
while (($#)); do
  case "$1" in
    --check) check=1 ;;
    --junit) junit="$2"; shift ;;
    *) echo "format.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
if ! command -v clang-format > /dev/null; then
  echo "format.sh: clang-format not found (apt-get install clang-format)" >&2
  [[ -n "$junit" ]] && mkdir -p "$(dirname "$junit")" && printf '%s\n' '<?xml version="1.0" encoding="UTF-8"?>' \
    '<testsuite name="clang_format" tests="1" failures="1"><testcase classname="clang_format" name="WholeTreeFormatted">' \
    '<failure message="clang-format not installed"/></testcase></testsuite>' > "$junit"
  exit 2
fi
mapfile -t files < <(git ls-files 'src/*' 'include/*' 'test/*' 'bench/*' | grep -E '\.(cpp|hpp|h)$' | grep -v '^test/fixtures/')
if ((!check)); then
  clang-format -i "${files[@]}"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run -Werror "$f" > /dev/null 2>&1 || bad+=("$f")
done
if [[ -n "$junit" ]]; then
  mkdir -p "$(dirname "$junit")"
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo "<testsuite name=\"clang_format\" tests=\"1\" failures=\"$((${#bad[@]} > 0))\">"
    echo "  <testcase classname=\"clang_format\" name=\"WholeTreeFormatted\">"
    ((${#bad[@]})) && echo "    <failure message=\"${#bad[@]} files not formatted: ${bad[*]}\"/>"
    echo "  </testcase>"
    echo "</testsuite>"
  } > "$junit"
fi
if ((${#bad[@]})); then
  printf 'format.sh: not formatted (run scripts/format.sh): %s\n' "${bad[@]}"
  exit 1
fi
echo "format.sh: ${#files[@]} files formatted"
