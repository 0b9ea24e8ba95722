#!/usr/bin/env bash
# Checks that every C++ and OpenCL source in the repository is formatted by .clang-format
# (clang-format from Debian, installed by scripts/setup.sh). Exit 0: formatted; 1: the files
# that are not are listed, with `clang-format -i FILE` as the fix. Run from anywhere.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format > /dev/null || { echo "check_format: clang-format is not installed (run scripts/setup.sh)" >&2; exit 2; }
bad=0
while IFS= read -r f; do
  [ -f "$f" ] || continue
  # OpenCL C files are formatted as C++ (.cl is not a suffix clang-format knows).
  if ! clang-format --assume-filename="${f%.cl}.cpp" "$f" | cmp -s - "$f"; then
    echo "not formatted: $f   (fix: clang-format -i $f)"
    bad=1
  fi
done < <(git ls-files '*.cpp' '*.h' '*.cl' 2>/dev/null || find . -name '*.cpp' -o -name '*.h' -o -name '*.cl')
exit $bad
