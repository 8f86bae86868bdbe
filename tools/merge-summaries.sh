#!/bin/sh
# Merges the summaries of a sharded batch (summary-K-of-N.csv and .jsonl, written by
# `bodyskin batch --shard K/N`) into OUTDIR/summary.csv and summary.jsonl, in input order:
# the same rows one unsharded batch would write. Plain POSIX sh, sort and sed.
#
# usage: tools/merge-summaries.sh OUTDIR [SHARD_DIR...]
#   SHARD_DIR: folders holding shards' summaries (default: OUTDIR itself), e.g. the OUTDIRs
#   copied back from several machines. Fails (exit 1) unless shards 1..N of one N are all there.
set -eu

[ $# -ge 1 ] || { echo "usage: $0 OUTDIR [SHARD_DIR...]" >&2; exit 2; }
out=$1
shift
[ $# -gt 0 ] || set -- "$out"

list=$(mktemp)
trap 'rm -f "$list"' EXIT
for d in "$@"; do
  for f in "$d"/summary-*-of-*.csv; do
    [ -e "$f" ] && printf '%s\n' "$f" >>"$list"
  done
done
[ -s "$list" ] || { echo "error: no summary-K-of-N.csv in $*" >&2; exit 1; }

# Every shard K of one N, exactly once.
ns=$(sed 's/.*summary-[0-9]*-of-\([0-9]*\)\.csv$/\1/' "$list" | sort -u)
[ "$(printf '%s\n' "$ns" | wc -l)" -eq 1 ] || { echo "error: shards of different N: $ns" >&2; exit 1; }
k=1
while [ "$k" -le "$ns" ]; do
  c=$(grep -c "summary-$k-of-$ns\.csv\$" "$list" || true)
  [ "$c" -eq 1 ] || { echo "error: shard $k of $ns: found $c summaries (need one)" >&2; exit 1; }
  k=$((k + 1))
done

# The index (first CSV column; first key of each JSONL object) orders and deduplicates.
merge() {  # merge EXT: write $out/summary.EXT
  tmp="$out/summary.$1.tmp-$$"
  first=$(head -n 1 "$list")
  if [ "$1" = csv ]; then
    head -n 1 "$first" >"$tmp"
    while IFS= read -r f; do tail -n +2 "$f"; done <"$list" | sort -t, -k1,1n -u >>"$tmp"
  else
    while IFS= read -r f; do cat "${f%.csv}.jsonl"; done <"$list" | sort -t: -k2,2n -u >"$tmp"
  fi
  mv "$tmp" "$out/summary.$1"
}
merge csv
merge jsonl
echo "merged $ns shards: $(($(wc -l <"$out/summary.csv") - 1)) scans -> $out/summary.csv"
