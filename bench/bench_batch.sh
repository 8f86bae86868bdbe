#!/bin/sh
# Batch throughput: scans per minute with --jobs 1 and --jobs 2, and the same batch sharded
# over two local "hosts" through GNU parallel (--sshlogin with an ssh stand-in that runs the
# command here) against one process. Prints the figures and the ratios.
#
# usage: bench/bench_batch.sh [BUILD_DIR] [SCANS] [FORMATS]
#   BUILD_DIR default build, SCANS default 12 (simulated from samples/mh_body_neutral.obj with
#   seeds 1..SCANS), FORMATS default stl (--formats of the batch).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
scans=${2:-12}
formats=${3:-stl}
bin=$build/bodyskin
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

mkdir -p "$work/scans"
i=1
while [ "$i" -le "$scans" ]; do
  "$bin" simulate "$root/samples/mh_body_neutral.obj" -o "$work/scans/s$i.ply" --seed "$i" \
    --rotate $((37 * i)) >/dev/null
  i=$((i + 1))
done

# seconds RUN_NAME COMMAND...: wall time through /usr/bin/time. A run that fails stops the
# benchmark: a failed scan is quick and would inflate the rate.
seconds() {
  name=$1
  shift
  if ! /usr/bin/time -f %e -o "$work/$name.time" "$@" >"$work/$name.log" 2>&1; then
    echo "bench_batch: the $name run failed:" >&2
    tail -5 "$work/$name.log" >&2
    exit 1
  fi
  tail -1 "$work/$name.time"
}
rate() { echo "$scans $1" | awk '{ printf "%.1f", 60 * $1 / $2 }'; }

opts="--formats $formats"
t1=$(seconds jobs1 "$bin" batch "$work/scans" -o "$work/jobs1" --jobs 1 $opts)
t2=$(seconds jobs2 "$bin" batch "$work/scans" -o "$work/jobs2" --jobs 2 $opts)

cat >"$work/local-ssh" <<'SSH'
#!/bin/sh
# ssh stand-in: drop the options and the host name, run the command on this machine.
while [ $# -gt 0 ]; do case $1 in -*) shift ;; *) shift; break ;; esac; done
[ "${1:-}" = "--" ] && shift
exec sh -c "$*"
SSH
chmod +x "$work/local-ssh"
tp=$(seconds parallel parallel --will-cite --ssh "$work/local-ssh" --sshlogin 1/hostA,1/hostB \
  "$bin" batch "$work/scans" -o "$work/sharded" --jobs 1 $opts --shard {}/2 ::: 1 2)
"$root/tools/merge-summaries.sh" "$work/sharded" >/dev/null

# Every scan converted, in every summary.
for d in jobs1 jobs2 sharded; do
  ok=$(awk -F, 'NR > 1 && $4 == "ok"' "$work/$d/summary.csv" | wc -l)
  if [ "$ok" -ne "$scans" ]; then
    echo "bench_batch: $d converted $ok of $scans scans" >&2
    exit 1
  fi
done

cut_timings() { sed 's/,[^,]*,[^,]*$//' "$1"; }
same=no
cut_timings "$work/jobs1/summary.csv" >"$work/a"
cut_timings "$work/sharded/summary.csv" >"$work/b"
cmp -s "$work/a" "$work/b" && same=yes
cut_timings "$work/jobs2/summary.csv" >"$work/c"
same12=no
cmp -s "$work/a" "$work/c" && same12=yes

echo "bench_batch: $scans scans, --formats $formats, $(nproc) cores"
echo "  --jobs 1                     ${t1} s  $(rate "$t1") scans/min"
speedup=$(echo "$t1 $t2" | awk '{ printf "%.2f", $1 / $2 }')
met=$(echo "$speedup" | awk '{ print ($1 >= 1.8) ? "met" : "NOT met" }')
echo "  --jobs 2                     ${t2} s  $(rate "$t2") scans/min  x$speedup vs --jobs 1 (target x1.8: $met)"
echo "  parallel, 2 hosts x 1 job    ${tp} s  $(rate "$tp") scans/min  x$(echo "$t2 $tp" | awk '{ printf "%.2f", $1 / $2 }') vs one process --jobs 2"
echo "  summaries equal without timings: jobs 1 = jobs 2: $same12, jobs 1 = merged shards: $same"
