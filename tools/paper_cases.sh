#!/usr/bin/env bash
# The paper's case matrix (inputs/paper/, flyer-impact-paper.md sec. 3.1 and 3.3) run
# end to end, and its comparison figures drawn:
#   sec. 3.1: setup A (explicit flyer) and setup B (shock-pulse face), inert, 3 km/s:
#     the centreline pressure of A and B at the times of the paper's Fig. 2
#     (centreline_<t>ns.png, from A_<t>ns.csv and B_<t>ns.csv);
#   sec. 3.3: cases 1-3 of Table 1, reactive, 3.3 km/s: the pyrometry temperature of
#     the crystal against time, the three cases on one figure as in the paper's Fig. 6
#     (pyrometry_cases.png, peak_cases.png, from case<N>_pyrometry.csv), and
#     pyrometry_peaks.csv: each case's highest grey-body temperature and its time next
#     to the paper's.
#
#   bash tools/paper_cases.sh [--out DIR] [--only sec3_1|sec3_3] [--reuse] [OVERRIDE...]
#
# OVERRIDEs (KEY=VALUE, as `amr run` takes them) apply to every run, e.g. the paper's
# resolution written in each deck's header, or `time.max_steps=3` for a smoke run. With
# --reuse, a run whose folder already holds its run_summary.json is not run again.
# DIR (default: out/paper_cases in the repository) is relative to the current folder.
# The program is $AMR (default: target/release/amr, built when missing). The reduced
# resolution of the decks takes about 25 minutes on 2 cores for the whole matrix.
set -euo pipefail

OUT=out/paper_cases
ONLY=""
REUSE=0
OVERRIDES=()
while [ $# -gt 0 ]; do
    case "$1" in
        --out) OUT=$(realpath -m "$2"); shift 2 ;;
        --only) ONLY=$2; shift 2 ;;
        --reuse) REUSE=1; shift ;;
        -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
        --*) echo "paper_cases.sh: unknown option $1" >&2; exit 2 ;;
        *) OVERRIDES+=("$1"); shift ;;
    esac
done
case "$ONLY" in
    ""|sec3_1|sec3_3) ;;
    *) echo "paper_cases.sh: --only takes sec3_1 or sec3_3, not $ONLY" >&2; exit 2 ;;
esac
[ -n "${AMR:-}" ] && AMR=$(realpath "$AMR")
cd "$(dirname "$0")/.."
if [ -z "${AMR:-}" ]; then
    AMR=target/release/amr
    [ -x "$AMR" ] || cargo build --release -p apps --bin amr
fi
mkdir -p "$OUT"

# run NAME: inputs/paper/NAME.ron into $OUT/NAME.
run() {
    local dir="$OUT/$1"
    if [ "$REUSE" = 1 ] && [ -f "$dir/run_summary.json" ]; then
        echo "== $1: reusing $dir"
        return
    fi
    echo "== $1: amr run inputs/paper/$1.ron --out $dir ${OVERRIDES[*]:-}"
    "$AMR" run "inputs/paper/$1.ron" --out "$dir" --quiet ${OVERRIDES[@]+"${OVERRIDES[@]}"}
}

# times DIR: "TIME PLOTFILE" per plotfile of DIR, into DIR/plotfile_times (read once).
times() {
    local p
    for p in "$1"/plt*; do
        echo "$("$AMR" info "$p" | awk 'NR == 1 { print $4 }') $p"
    done > "$1/plotfile_times"
}

# plot_at DIR TIME: the plotfile of DIR nearest in time to TIME (seconds).
plot_at() {
    awk -v t="$2" '
        { d = $1 - t; if (d < 0) d = -d; if (best == "" || d < best) { best = d; path = $2 } }
        END { print path }' "$1/plotfile_times"
}

if [ "$ONLY" != sec3_3 ]; then
    run sec3_1_flyer
    run sec3_1_pulse
    times "$OUT/sec3_1_flyer"
    times "$OUT/sec3_1_pulse"
    # The paper's Fig. 2 times (ns) on the centreline x = 40 um.
    for ns in 3 5 9 14 26; do
        for setup in A B; do
            dir=$OUT/sec3_1_flyer
            [ $setup = B ] && dir=$OUT/sec3_1_pulse
            pf=$(plot_at "$dir" "${ns}e-9")
            "$AMR" lineout "$pf" --field pressure --axis y --through 40e-6 > "$OUT/${setup}_${ns}ns.csv"
        done
        "$AMR" chart "$OUT/A_${ns}ns.csv" "$OUT/B_${ns}ns.csv" --x y --y pressure \
            --label "A flyer" --label "B pulse" --title "centreline pressure, ${ns} ns" \
            -o "$OUT/centreline_${ns}ns.png"
    done
    echo "sec. 3.1: $OUT/centreline_{3,5,9,14,26}ns.png"
fi

if [ "$ONLY" != sec3_1 ]; then
    for n in 1 2 3; do
        run "sec3_3_case$n"
        "$AMR" pyrometry "$OUT/sec3_3_case$n"/plt* --material crystal --above 2000,4000 \
            --plot "$OUT/case${n}_pyrometry.png" > "$OUT/case${n}_pyrometry.csv"
    done
    csvs=("$OUT"/case{1,2,3}_pyrometry.csv)
    labels=(--label "case 1 EPP const Cv" --label "case 2 EPP Debye Cv" --label "case 3 M-JC Debye Cv")
    "$AMR" chart "${csvs[@]}" --x time --y temperature "${labels[@]}" \
        --title "crystal pyrometry temperature (K)" -o "$OUT/pyrometry_cases.png"
    "$AMR" chart "${csvs[@]}" --x time --y peak_temperature "${labels[@]}" \
        --title "crystal peak cell temperature (K)" -o "$OUT/peak_cases.png"
    # The highest grey-body temperature of each case against the paper's Fig. 6 peaks
    # (case 1 8300 K, case 2 over 7900 K, case 3 6600 K at about 8 ns).
    {
        echo "case,time,temperature,paper_temperature"
        for n in 1 2 3; do
            paper=$(echo "8300 7900 6600" | cut -d' ' -f$n)
            awk -F, -v n=$n -v paper="$paper" '
                NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
                best == "" || $col["temperature"] + 0 > best {
                    best = $col["temperature"] + 0; time = $col["time"] }
                END { print n "," time "," best "," paper }' "$OUT/case${n}_pyrometry.csv"
        done
    } > "$OUT/pyrometry_peaks.csv"
    cat "$OUT/pyrometry_peaks.csv"
    echo "sec. 3.3: $OUT/pyrometry_cases.png, $OUT/peak_cases.png"
fi
