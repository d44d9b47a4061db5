#!/bin/sh
# The peak memory of ipc runs, every process of the run and its /dev/shm pages together,
# for refitting `preflight::memory_need` (orchestrator/src/ipc/preflight.rs) when the data
# plane changes. Each run goes into a fresh memory cgroup (v1, or v2 with memory.peak) below
# this shell's own, without a limit; its peak usage is read after the run. Beside it, the
# largest sum of the processes' PSS (/proc/PID/smaps_rollup) and the largest drop of
# MemAvailable, sampled every 0.2 s (both noisy: other jobs move MemAvailable, and PSS
# leaves out /dev/shm pages no process maps). Needs root (or a delegated cgroup).
#
#   scripts/memory-fit.sh [SWARM] > memory.tsv
#   NS="20 50 100 200" DETECTORS="none aapd" EXCHANGES="global local" DURATION=900 ...
#
# The arena of N robots is scaled by sqrt(N / DENSITY) (default 10, as in `swarm scale`
# and the targets; 0: the paper's arena). Local exchange takes the most, and more
# the longer the run (a robot opens the services of the cells it enters): fit to 900 s.
set -eu
swarm=${1:-target/release/swarm}
ns=${NS:-20 50 100 200}
detectors=${DETECTORS:-none aapd}
exchanges=${EXCHANGES:-global local}
duration=${DURATION:-900}
density=${DENSITY:-10}

own=$(sed -n 's/^[0-9]*:memory:\(.*\)/\1/p' /proc/self/cgroup)
if [ -n "$own" ]; then
    base=/sys/fs/cgroup/memory$own
    peak_file=memory.max_usage_in_bytes
else
    base=/sys/fs/cgroup$(sed -n 's/^0:://p' /proc/self/cgroup)
    peak_file=memory.peak
fi
avail() { awk '/^MemAvailable:/ { printf "%.0f\n", $2 * 1024 }' /proc/meminfo; }
pss() {
    total=0
    for p in $(cat "$1/cgroup.procs"); do
        kb=$(awk '/^Pss:/ { print $2 }' "/proc/$p/smaps_rollup" 2>/dev/null || true)
        total=$((total + ${kb:-0}))
    done
    echo $((total * 1024))
}

printf 'N\tdetector\texchange\tpeak_cgroup_MB\tpeak_pss_MB\tmem_available_drop_MB\twall_s\n'
for n in $ns; do
    scale=$(awk -v n="$n" -v d="$density" 'BEGIN { printf "%.6f", (d > 0 ? sqrt(n / d) : 1) }')
    for detector in $detectors; do
        for exchange in $exchanges; do
            cg=$base/swarm-memory-fit-$$
            mkdir "$cg"
            before=$(avail)
            start=$(date +%s.%N)
            sh -c 'echo $$ > "$1/cgroup.procs" && shift && exec "$@"' sh "$cg" \
                "$swarm" run --quiet --robots "$n" --arena-scale "$scale" --detector "$detector" \
                --exchange "$exchange" --duration "$duration" >/dev/null &
            run=$!
            low=$before
            max_pss=0
            while kill -0 "$run" 2>/dev/null; do
                a=$(avail)
                [ "$a" -lt "$low" ] && low=$a
                p=$(pss "$cg")
                [ "$p" -gt "$max_pss" ] && max_pss=$p
                sleep 0.2
            done
            wait "$run" || echo "run N = $n $detector $exchange failed" >&2
            end=$(date +%s.%N)
            peak=$(cat "$cg/$peak_file")
            rmdir "$cg"
            awk -v n="$n" -v d="$detector" -v e="$exchange" -v c="$peak" -v p="$max_pss" \
                -v m=$((before - low)) -v s="$start" -v t="$end" \
                'BEGIN { printf "%d\t%s\t%s\t%.0f\t%.0f\t%.0f\t%.1f\n", n, d, e, c / 1e6, p / 1e6, m / 1e6, t - s }'
        done
    done
done
