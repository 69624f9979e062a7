#!/usr/bin/env bash
# The tree follows .clang-format (issue 11): every C++ source and header of the project, as
# clang-format-14 would write it. Fails naming the files that differ, with the command that fixes
# them. Files: the tracked ones in a git checkout, else every .cpp/.hpp outside build folders.
set -euo pipefail
root=${1:?usage: format_check.sh SOURCE_DIR}
cd "$root"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
else
  mapfile -t files < <(find . -name '*.[ch]pp' -not -path './build*' | sort)
fi
[ ${#files[@]} -gt 0 ] || { echo "format_check: no sources under $root" >&2; exit 1; }
# One clang-format run over every file (one process per file took a minute on a busy machine);
# its warnings name each file that differs ("FILE:LINE:COL: error: code should be clang-formatted").
status=0
log=$(clang-format-14 --dry-run --Werror "${files[@]}" 2>&1) || status=$?
mapfile -t bad < <(printf '%s\n' "$log" | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' | sort -u)
if [ "$status" -ne 0 ] && [ ${#bad[@]} -eq 0 ]; then
  printf '%s\n' "$log" | head -5 >&2
  echo "format_check: clang-format-14 failed (status $status)" >&2
  exit 1
fi
echo "format_check: ${#files[@]} files, ${#bad[@]} not as .clang-format writes them"
if [ ${#bad[@]} -gt 0 ]; then
  printf '  %s\n' "${bad[@]}"
  echo "fix: clang-format-14 -i ${bad[*]}"
  exit 1
fi
