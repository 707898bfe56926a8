#!/usr/bin/env bash
# MPI scale-out of dem-run on two cores: the periodic box (data/scenes/periodic_box.toml)
# scaled to 10^5 spheres, run three ways, alternating, REPEAT times:
#   (a) serial, 1 thread          dem-run scene.toml --threads 1
#   (b) 1 rank x 2 threads        dem-run scene.toml --threads 2
#   (c) 2 ranks x 1 thread        mpirun --oversubscribe -np 2 dem-run scene.toml --threads 1
# It reports the median wall time of the stepping (the "wall X s" of dem-run's summary line
# "dem-run: t = ...", which leaves out the seeding and the start-up), the speed-up over (a)
# and the parallel efficiency (speed-up / 2 cores) of (b) and (c), the ghosts of (c) (from
# "dem-run: 2 ranks: G ghosts now, …; ..."), and the bytes each rank sends per step, computed
# from the ghost count (not measured by MPI, see below). The first repetition of each
# configuration also writes the final particles (-o) and the three files must be
# byte-identical (the script fails otherwise); -o is written after the stepping, so it does
# not change the wall figure.
#
# Run (from anywhere; needs a release dem-run built with MPI and Open MPI's mpirun):
#   cargo build --release --locked --workspace --all-targets --features dem-run/mpi
#   bash scripts/bench_mpi.sh
# Knobs (environment):
#   END=0.002     simulated end time, s (dt is about 1.65e-6 s: about 1200 steps); also the
#                 frame interval, so the run writes few frames
#   REPEAT=3      repetitions of each configuration (the median is reported)
#   BIN=...       the dem-run binary (default: target/release/dem-run of this checkout); use a
#                 copy when the tree is being rebuilt while the benchmark runs
#   MPIRUN=mpirun the MPI launcher
#   RETRIES=3     reruns of a run that another process disturbed (see below)
# Keep the machine otherwise idle: the numbers are wall times on 2 cores. Before each run the
# script waits (up to 10 min) until the machine is idle for 2 s, and after it compares the CPU
# time the whole machine used during the run (/proc/stat, steal included) with the run's own
# (its processes' user + system time): a run in which others used more than 5 % of a core is
# "disturbed" and run again, up to RETRIES times; one still disturbed is kept, and marked.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BIN=${BIN:-$ROOT/target/release/dem-run}
MPIRUN=${MPIRUN:-mpirun}
END=${END:-0.002}
REPEAT=${REPEAT:-3}
RETRIES=${RETRIES:-3}
N=100000
# Open MPI refuses to start as root without these (containers, CI).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

[[ -x $BIN ]] || { echo "bench_mpi: no dem-run at $BIN (build it, or set BIN)" >&2; exit 1; }
command -v "$MPIRUN" >/dev/null || { echo "bench_mpi: no $MPIRUN on PATH" >&2; exit 1; }

WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# --- The scene: the periodic box with 10x the particles ------------------------------------
# The template seeds a loose cubic lattice (pitch 3.15 mm = 1.05 d_max) bottom-up in a
# 0.06 x 0.06 x 0.12 m box: 19 x 19 sites a layer. 0.13 m holds 41 sites a row, 1681 a layer,
# so 10^5 spheres take 60 layers (0.189 m) of a 0.26 m tall box. Periodic x and y and the
# floor plane are kept; the scene refers to no other file, so it can live in $WORK.
SCENE=$WORK/scene.toml
sed -e 's/^hi = \[.*\]$/hi = [0.13, 0.13, 0.26]/' \
    -e "s/^count = [0-9]*\$/count = $N/" \
    -e "s/^end_time = .*\$/end_time = $END/" \
    -e "s/^frame_interval = .*\$/frame_interval = $END/" \
    "$ROOT/data/scenes/periodic_box.toml" >"$SCENE"
for want in 'hi = \[0.13, 0.13, 0.26\]' "count = $N" "end_time = $END" "frame_interval = $END" \
            'periodic = \["x", "y"\]' 'name = "floor"'; do
    grep -q "^$want" "$SCENE" || { echo "bench_mpi: scene edit failed ($want); has periodic_box.toml changed?" >&2; exit 1; }
done

# --- Others on the machine ----------------------------------------------------------------
HZ=$(getconf CLK_TCK)
# CPU seconds the machine has been busy (user, nice, system, irq, softirq, steal).
machine_busy() { awk -v hz="$HZ" '/^cpu /{print ($2 + $3 + $4 + $7 + $8 + $9) / hz; exit}' /proc/stat; }
# CPU seconds of this shell's finished children and their descendants (cutime + cstime).
own_cpu() { awk -v hz="$HZ" '{sub(/^.*\) /, ""); print ($14 + $15) / hz}' "/proc/$$/stat"; }
# Wait until the machine is idle (under 0.1 CPU-s busy in 2 s), at most 10 minutes.
wait_idle() {
    local t b0
    for t in $(seq 1 300); do
        b0=$(machine_busy)
        sleep 2
        awk -v a="$b0" -v b="$(machine_busy)" 'BEGIN {exit !(b - a < 0.1)}' && return 0
        ((t % 30)) || echo "# waiting for the machine to be idle ($((2 * t)) s)" >&2
    done
    echo "# the machine did not become idle: running anyway" >&2
}

# --- One run: its stderr kept in $WORK/<config>.<rep>.err ----------------------------------
# run CONFIG REP [extra dem-run args...]: waits for an idle machine, runs once (again while
# disturbed, up to RETRIES times), checks the run and prints its wall time.
run() {
    local cfg=$1 rep=$2 try b0 c0 t0 foreign
    shift 2
    for try in $(seq 0 "$RETRIES"); do
        wait_idle
        b0=$(machine_busy) c0=$(own_cpu) t0=$EPOCHREALTIME
        run_once "$cfg" "$rep" "$@"
        # Others' CPU seconds during the run, and whether they exceed 5 % of a core.
        foreign=$(awk -v b="$(machine_busy)" -v b0="$b0" -v c="$(own_cpu)" -v c0="$c0" \
            'BEGIN {printf "%.2f", (b - b0) - (c - c0)}')
        if awk -v f="$foreign" -v t="$(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN {print b - a}')" \
            'BEGIN {exit !(f <= 0.05 * t)}'; then
            echo "run $rep $cfg: wall $(wall_of "$WORK/$cfg.$rep.err") s (others: ${foreign} CPU-s)"
            return
        fi
        echo "# run $rep $cfg disturbed (others: ${foreign} CPU-s, wall $(wall_of "$WORK/$cfg.$rep.err") s)" >&2
    done
    echo "run $rep $cfg: wall $(wall_of "$WORK/$cfg.$rep.err") s (DISTURBED: others ${foreign} CPU-s)"
}

run_once() {
    local cfg=$1 rep=$2
    shift 2
    local err=$WORK/$cfg.$rep.err
    case $cfg in
        a) "$BIN" "$SCENE" --threads 1 "$@" 2>"$err" ;;
        b) "$BIN" "$SCENE" --threads 2 "$@" 2>"$err" ;;
        c) "$MPIRUN" --oversubscribe -np 2 "$BIN" "$SCENE" --threads 1 "$@" 2>"$err" ;;
    esac || { echo "bench_mpi: run $cfg.$rep failed:" >&2; tail -5 "$err" >&2; exit 1; }
    if grep -qi 'error' "$err"; then
        echo "bench_mpi: run $cfg.$rep reported an error:" >&2; grep -i error "$err" >&2; exit 1
    fi
    grep -q "^dem-run: $N particles\$" "$err" ||
        { echo "bench_mpi: run $cfg.$rep does not report $N particles" >&2; exit 1; }
    grep -q '^dem-run: t = ' "$err" || { echo "bench_mpi: run $cfg.$rep has no summary" >&2; exit 1; }
}

# The stepping's wall time, s, of a run's stderr.
wall_of() { sed -n 's/^dem-run: t = .*; wall \([0-9.]*\) s;.*/\1/p' "$1"; }
# The median of the numbers on stdin.
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

echo "# bench_mpi: $N spheres, END = $END s, REPEAT = $REPEAT"
echo "# binary: $BIN (checkout $(git -C "$ROOT" describe --always --dirty 2>/dev/null || echo '?'); the binary's source only if it was built from it)"
echo "# machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1)"
echo "# load before: $(uptime)"

for rep in $(seq 1 "$REPEAT"); do
    for cfg in a b c; do
        if [[ $rep == 1 ]]; then
            run "$cfg" "$rep" -o "$WORK/final.$cfg.csv"
        else
            run "$cfg" "$rep"
        fi
    done
done
echo "# load after: $(uptime)"

# --- Same final state, bit for bit -------------------------------------------------------
if cmp -s "$WORK/final.a.csv" "$WORK/final.b.csv" && cmp -s "$WORK/final.a.csv" "$WORK/final.c.csv"; then
    echo "final particles (a) = (b) = (c): identical"
else
    echo "bench_mpi: final particles differ between configurations" >&2
    exit 1
fi

# --- Ghosts of the 2-rank run --------------------------------------------------------------
# "dem-run: 2 ranks: G ghosts now; particles per rank: max M / mean A = R": G is summed over
# the ranks and counts every ghost a rank holds, its own periodic images included (refreshed
# every step as the others, but they never leave the rank). The serial run's "periodic: ...
# P ghosts now" are exactly those self images (the brick makes the serial comparisons), so
# G - P ghosts come from the other rank. The state is the same in every repetition.
ranks_line=$(grep '^dem-run: 2 ranks: ' "$WORK/c.1.err") ||
    { echo "bench_mpi: no '2 ranks' line: was dem-run built with --features dem-run/mpi?" >&2; exit 1; }
read -r G PMAX PMEAN <<<"$(sed 's/^dem-run: 2 ranks: \([0-9]*\) ghosts now[^;]*; particles per rank: max \([0-9]*\) \/ mean \([0-9.]*\) = .*/\1 \2 \3/' <<<"$ranks_line")"
P=$(sed -n 's/^dem-run: periodic: .*, \([0-9]*\) ghosts now$/\1/p' "$WORK/a.1.err")
echo "$ranks_line"

# --- Table ---------------------------------------------------------------------------------
ta=$(for r in $(seq 1 "$REPEAT"); do wall_of "$WORK/a.$r.err"; done | median)
tb=$(for r in $(seq 1 "$REPEAT"); do wall_of "$WORK/b.$r.err"; done | median)
tc=$(for r in $(seq 1 "$REPEAT"); do wall_of "$WORK/c.$r.err"; done | median)
steps=$(sed -n 's/^dem-run: t = .* after \([0-9]*\) steps,.*/\1/p' "$WORK/a.1.err")
echo
echo "$steps steps of $N particles; median of $REPEAT runs"
awk -v ta="$ta" -v tb="$tb" -v tc="$tc" -v n="$N" -v steps="$steps" \
    -v g="$G" -v p="$P" -v pmax="$PMAX" -v pmean="$PMEAN" 'BEGIN {
    printf "| configuration | median wall s | particle-steps/s | speed-up | efficiency | ghosts / particles per rank |\n"
    printf "|---|---|---|---|---|---|\n"
    printf "| (a) serial, 1 thread | %.2f | %.3e | 1 | 1 | - |\n", ta, n * steps / ta
    printf "| (b) 1 rank x 2 threads | %.2f | %.3e | %.3f | %.3f | - |\n", tb, n * steps / tb, ta / tb, ta / tb / 2
    printf "| (c) 2 ranks x 1 thread | %.2f | %.3e | %.3f | %.3f | %.4f (%.4f from the other rank) |\n", \
        tc, n * steps / tc, ta / tc, ta / tc / 2, g / 2 / pmean, (g - p) / 2 / pmean
    # Bytes per step per rank, computed: every step each ghost is refreshed from its owner
    # with FORWARD_WORDS = 12 words of 8 bytes (position, radius, velocity, spin, mass,
    # phase; MpiDomain::forward in crates/mpi/src/world.rs), and one MPI_Allreduce of 3
    # doubles decides the rebuild and gives the largest speeds (solver/src/solver/integrate.rs).
    # The exchanges at rebuilds (migration, ghost lists, balancing) are not counted.
    gr = g / 2; rr = (g - p) / 2
    printf "\nghosts (c): %d in all, %.0f per rank (%.0f of them from the other rank, %.0f own periodic images); particles per rank max %d / mean %.1f\n", \
        g, gr, rr, p / 2, pmax, pmean
    printf "bytes per step per rank (computed): 96 x %.0f + 24 = %.0f B in all, %.0f B of it to the other rank\n", \
        gr, 96 * gr + 24, 96 * rr + 24
}'
