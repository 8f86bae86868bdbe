#!/bin/sh
# Batch throughput: scans per minute with --jobs 1 and --jobs 2, and the same batch sharded
# over two local "hosts" through GNU parallel (--sshlogin with an ssh stand-in that runs the
# command here) against one process. Prints the figures and the ratios.
#
# usage: bench/bench_batch.sh [BUILD_DIR] [SCANS] [FORMATS] [ROUNDS]
#   BUILD_DIR default build, SCANS default 12 (simulated from samples/mh_body_neutral.obj with
#   seeds 1..SCANS), FORMATS default stl (--formats of the batch), ROUNDS default 3.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
scans=${2:-12}
formats=${3:-stl}
rounds=${4:-3}
bin=$build/bodyskin
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

mkdir -p "$work/scans" "$work/logs"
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
  if ! /usr/bin/time -f %e -o "$work/logs/$name.time" "$@" >"$work/logs/$name.log" 2>&1; then
    echo "bench_batch: the $name run failed:" >&2
    tail -5 "$work/logs/$name.log" >&2
    exit 1
  fi
  tail -1 "$work/logs/$name.time"
}
rate() { echo "$scans $1" | awk '{ printf "%.1f", 60 * $1 / $2 }'; }

opts="--formats $formats"
cat >"$work/local-ssh" <<'SSH'
#!/bin/sh
# ssh stand-in: drop the options and the host name, run the command on this machine.
while [ $# -gt 0 ]; do case $1 in -*) shift ;; *) shift; break ;; esac; done
[ "${1:-}" = "--" ] && shift
exec sh -c "$*"
SSH
chmod +x "$work/local-ssh"

# ROUNDS rounds, the three runs interleaved in each (this VM's speed drifts by tens of
# per cent from minute to minute): the fastest and the median of each, and their ratios.
: >"$work/t1"
: >"$work/t2"
: >"$work/tp"
r=1
while [ "$r" -le "$rounds" ]; do
  seconds "jobs1-$r" "$bin" batch "$work/scans" -o "$work/jobs1-$r" --jobs 1 $opts >>"$work/t1"
  seconds "jobs2-$r" "$bin" batch "$work/scans" -o "$work/jobs2-$r" --jobs 2 $opts >>"$work/t2"
  seconds "parallel-$r" parallel --will-cite --ssh "$work/local-ssh" --sshlogin 1/hostA,1/hostB \
    "$bin" batch "$work/scans" -o "$work/sharded-$r" --jobs 1 $opts --shard {}/2 ::: 1 2 >>"$work/tp"
  "$root/tools/merge-summaries.sh" "$work/sharded-$r" >/dev/null
  r=$((r + 1))
done
best() { sort -n "$1" | head -1; }
median() { sort -n "$1" | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# Every scan converted, in every summary.
for d in "$work"/jobs1-* "$work"/jobs2-* "$work"/sharded-*; do
  ok=$(awk -F, 'NR > 1 && $4 == "ok"' "$d/summary.csv" | wc -l)
  if [ "$ok" -ne "$scans" ]; then
    echo "bench_batch: $(basename "$d") converted $ok of $scans scans" >&2
    exit 1
  fi
done

cut_timings() { sed 's/,[^,]*,[^,]*$//' "$1"; }
cut_timings "$work/jobs1-1/summary.csv" >"$work/a"
same12=yes
same=yes
for d in "$work"/jobs2-*; do cut_timings "$d/summary.csv" | cmp -s - "$work/a" || same12=no; done
for d in "$work"/sharded-*; do cut_timings "$d/summary.csv" | cmp -s - "$work/a" || same=no; done

t1=$(best "$work/t1") t2=$(best "$work/t2") tp=$(best "$work/tp")
m1=$(median "$work/t1") m2=$(median "$work/t2") mp=$(median "$work/tp")
ratio() { echo "$1 $2" | awk '{ printf "%.2f", $1 / $2 }'; }
speedup=$(ratio "$t1" "$t2")
met=$(echo "$speedup" | awk '{ print ($1 >= 1.8) ? "met" : "NOT met" }')
echo "bench_batch: $scans scans, --formats $formats, $(nproc) cores, fastest (median) of $rounds rounds"
echo "  --jobs 1                     ${t1} s ($m1)  $(rate "$t1") scans/min"
echo "  --jobs 2                     ${t2} s ($m2)  $(rate "$t2") scans/min  x$speedup (x$(ratio "$m1" "$m2")) vs --jobs 1 (target x1.8: $met)"
echo "  parallel, 2 hosts x 1 job    ${tp} s ($mp)  $(rate "$tp") scans/min  x$(ratio "$t2" "$tp") (x$(ratio "$m2" "$mp")) vs one process --jobs 2"
echo "  summaries equal without timings: jobs 1 = jobs 2: $same12, jobs 1 = merged shards: $same"
