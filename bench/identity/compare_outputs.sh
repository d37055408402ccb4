#!/usr/bin/env bash
# Compares two recordings of record_outputs.sh: every table, export and frame file byte for byte, and
# every grid value for value. Prints each difference (with h5diff's account of a differing table) and
# exits 1 if there is any, 0 if the two are the same.
#
#   bash bench/identity/compare_outputs.sh /tmp/before /tmp/after
set -euo pipefail
if [ $# -ne 2 ] || [ "$1" = --help ] || [ "$1" = -h ]; then
  sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'
  [ $# -eq 1 ] && exit 0 || exit 2
fi
before="$1" after="$2"
status=0
shopt -s nullglob
manifests=("$before"/*.manifest)
[ ${#manifests[@]} -gt 0 ] || { echo "compare_outputs.sh: no *.manifest in $before" >&2; exit 2; }
for manifest in "${manifests[@]}"; do
  model="$(basename "$manifest" .manifest)"
  if [ ! -f "$after/$model.manifest" ]; then
    echo "$model: not recorded in $after"; status=1; continue
  fi
  if cmp -s "$manifest" "$after/$model.manifest"; then
    echo "$model: $(wc -l < "$manifest") outputs identical"
    continue
  fi
  status=1
  echo "$model: differs"
  diff <(cut -d' ' -f1 "$manifest" | sort -u) <(cut -d' ' -f1 "$after/$model.manifest" | sort -u) | sed 's/^/  files: /' || true
  diff "$manifest" "$after/$model.manifest" | grep '^[<>]' | cut -d' ' -f2 | sort -u | while read -r file; do
    echo "  $file"
    case "$file" in
      *.h5) h5diff -r "$before/$model/$file" "$after/$model/$file" 2>&1 | head -20 | sed 's/^/    /' || true ;;
      *.vdb) diff <(grep "^$file " "$manifest") <(grep "^$file " "$after/$model.manifest") | sed 's/^/    /' || true ;;
    esac
  done
done
exit $status
