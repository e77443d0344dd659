#!/usr/bin/env bash
# The "identical output" check of a refactoring: runs tests/compare/outputs.sh on revision
# BEFORE (a temporary worktree) and on this checkout, then diffs the two sets of outputs.
# Exit 0 when they are identical.
#
#   tests/compare/compare-outputs.sh BEFORE [WORKDIR]
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
before="$1"
work="${2:-$(mktemp -d)}"
mkdir -p "$work"
if [ ! -d "$work/before-tree" ]; then
  git -C "$here" worktree add -q --detach "$work/before-tree" "$before"
fi
# The script of this checkout runs on both trees (the old tree may not have it).
bash "$here/tests/compare/outputs.sh" "$work/before-tree" "$work/before"
bash "$here/tests/compare/outputs.sh" "$here" "$work/after"
if diff -r -x .models -x .files "$work/before" "$work/after"; then
  echo "identical: $(ls "$work/after" | wc -l) outputs"
else
  echo "outputs differ (see the diff above)"
  exit 1
fi
