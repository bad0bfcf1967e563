#!/usr/bin/env bash
# Formats every C++ file of the repository with .clang-format (clang-format 14, Debian's).
#   scripts/format.sh           rewrite the files in place
#   scripts/format.sh --check   change nothing; exit 1 naming each file that is not formatted
#                               (the Format.EveryCppFileIsFormatted test, so CI fails on one)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "format.sh: clang-format is missing (apt-get install clang-format)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.h' '*.hpp' '*.cc')
if [[ "${1:-}" == "--check" ]]; then
  # One clang-format for all files; it names each file it would change (code-too-long... lines).
  out=$(clang-format --style=file --dry-run "${files[@]}" 2>&1 || true)
  bad=$(grep -oE '^[^:]+:[0-9]+:[0-9]+: (warning|error)' <<<"$out" | cut -d: -f1 | sort -u || true)
  [[ -z "$bad" ]] && exit 0
  sed 's/$/: not formatted (scripts\/format.sh fixes it)/' <<<"$bad"
  exit 1
fi
clang-format --style=file -i "${files[@]}"
