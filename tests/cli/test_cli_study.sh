#!/usr/bin/env bash
# hcsl study end to end: one run and three shards run as separate processes, merged, give
# byte-identical tables; a study killed midway (kill -9) and restarted recomputes only the
# missing rows and ends with the same files; bad input (a key path naming nothing, a wrong value
# type, a figure the set-up cannot produce, shard 0/0 and 3/2) is one clear error before any
# point runs, leaving no output; baseline + check pass on the same output and fail, listing the
# point and seed and writing JUnit XML, on a worsened one.
# Usage: test_cli_study.sh HCSL_BINARY SOURCE_DIR
set -u
hcsl=$(realpath "$1")
src=$(realpath "$2")
work=$(mktemp -d)
source "$src/tests/cli/cli_checks.sh"
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }

scene="$src/scenes/thesis/bw-two-planes-32.json"
cat >"$work/s.json" <<JSON
{ "scene": "$scene",
  "parameters": { "projector.pattern_sets.0.patterns": [6, 8, 10] },
  "seeds": [1, 2] }
JSON

# --- one run vs three shards in separate processes ---
"$hcsl" -q study "$work/s.json" -o "$work/whole" --no-plots >"$work/whole.txt" || fail "whole run exit code"
grep -q "6 rows, 6 computed, 0 reused, complete" "$work/whole.txt" || fail "whole run counts: $(tail -1 "$work/whole.txt")"
pids=()
for k in 1 2 3; do
  "$hcsl" -q --threads 1 study "$work/s.json" -o "$work/shard$k" --shard "$k/3" --no-plots >"$work/shard$k.txt" &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || fail "a shard exited non-zero"; done
grep -q "shard 2/3: 2 rows, 2 computed" "$work/shard2.txt" || fail "shard 2/3 counts: $(tail -1 "$work/shard2.txt")"
"$hcsl" -q study merge "$work/shard1" "$work/shard2" "$work/shard3" -o "$work/merged" --no-plots >/dev/null || fail "merge exit code"
for f in results.csv results.json summary.txt pareto.csv manifest.json; do
  cmp -s "$work/whole/$f" "$work/merged/$f" || fail "merge: $f differs from the single run"
done
diff -r "$work/whole/points" "$work/merged/points" >/dev/null || fail "merge: points differ"
[ "$(wc -l <"$work/whole/results.csv")" -eq 7 ] || fail "results.csv: 6 rows + header expected"
head -1 "$work/whole/results.csv" | grep -q "^point,seed,projector.pattern_sets.0.patterns,acquisition_s,relative_l2" || fail "results.csv header: $(head -1 "$work/whole/results.csv")"
ANY_LINES=0 check_cli_error merge-missing "point 1 seed 1 is in none" "$work/out-merge" "$work" -- \
  "$hcsl" -q study merge "$work/shard1" "$work/shard3" -o "$work/out-merge"

# --- tools/slurm-study.sbatch with faked array variables (0-based array: --array=0-2) ---
for id in 0 1 2; do
  SLURM_ARRAY_TASK_ID=$id SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_COUNT=3 SLURM_CPUS_PER_TASK=1 HCSL="$hcsl" \
    bash "$src/tools/slurm-study.sbatch" "$work/s.json" "$work/slurm" >/dev/null || fail "slurm task $id"
done
"$hcsl" -q study merge "$work"/slurm-shard*-of-3 -o "$work/slurm" --no-plots >/dev/null || fail "slurm merge"
cmp -s "$work/whole/results.csv" "$work/slurm/results.csv" || fail "slurm: merged results differ from the single run"
(unset SLURM_ARRAY_TASK_ID; bash "$src/tools/slurm-study.sbatch" "$work/s.json" "$work/x" 2>/dev/null) && fail "slurm script ran outside an array"

# --- killed midway (kill -9), restarted: only the missing rows are computed ---
"$hcsl" -q --threads 1 study "$work/s.json" -o "$work/killed" --no-plots >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  [ "$(ls "$work/killed/points" 2>/dev/null | grep -c '\.json$')" -ge 2 ] && break
  sleep 0.05
done
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
done_before=$(ls "$work/killed/points" | grep -c '\.json$')
"$hcsl" -q study "$work/s.json" -o "$work/killed" --no-plots >"$work/resumed.txt" || fail "resume exit code"
line=$(grep "rows," "$work/resumed.txt")
computed=$(echo "$line" | sed -E 's/.* ([0-9]+) computed.*/\1/')
reused=$(echo "$line" | sed -E 's/.* ([0-9]+) reused.*/\1/')
[ "$reused" -eq "$done_before" ] || fail "resume reused $reused rows, $done_before were finished"
[ $((computed + reused)) -eq 6 ] || fail "resume computed $computed + reused $reused != 6"
[ "$reused" -ge 2 ] && [ "$reused" -lt 6 ] || echo "note: the kill landed after $reused rows"
for f in results.csv results.json summary.txt pareto.csv; do
  cmp -s "$work/whole/$f" "$work/killed/$f" || fail "resumed: $f differs from the uninterrupted run"
done
[ ! -e "$work/killed/.scratch" ] || fail "resumed: scratch left behind"
echo "ok   resume: $done_before rows finished before the kill, $computed computed after"

# --- bad input: one line, before any point runs, no output ---
expect_error() {
  local name=$1 pattern=$2 file=$3
  shift 3
  check_cli_error "$name" "$pattern" "$work/out-$name" "$work" -- "$hcsl" -q study "$file" -o "$work/out-$name" "$@"
}
sed -e 's/projector.pattern_sets.0.patterns/projector.pattern_sets.0.patterns_count/' "$work/s.json" >"$work/bad-key.json"
expect_error key-names-nothing "patterns_count" "$work/bad-key.json"
sed -e 's/\[6, 8, 10\]/["six"]/' "$work/s.json" >"$work/bad-type.json"
expect_error wrong-type "patterns" "$work/bad-type.json"
cat >"$work/bad-figure.json" <<JSON
{ "scene": "$scene", "figures": ["relative_l2", "classification_accuracy"] }
JSON
expect_error figure-not-produced "classification_accuracy.*cannot be produced" "$work/bad-figure.json"
expect_error shard-0-0 "--shard: expected K/N with 1 <= K <= N, got 0/0" "$work/s.json" --shard 0/0
expect_error shard-3-2 "--shard: expected K/N with 1 <= K <= N, got 3/2" "$work/s.json" --shard 3/2

# --- baseline and check ---
"$hcsl" -q study baseline "$work/whole" -o "$work/base.json" >/dev/null || fail "baseline exit code"
"$hcsl" -q study check "$work/merged" --baseline "$work/base.json" --junit "$work/ok.xml" >"$work/check.txt" || fail "check of the same results failed: $(cat "$work/check.txt")"
grep -q 'failures="0"' "$work/ok.xml" || fail "junit of a passing check"
python3 - "$work/base.json" "$work/worse.json" <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))
for f in b["rows"][3]["figures"]:
    if f["column"] == "relative_l2":
        f["value"] *= 0.5   # the stored error was half: today's result is a regression
json.dump(b, open(sys.argv[2], "w"))
PY
"$hcsl" -q study check "$work/whole" --baseline "$work/worse.json" --junit "$work/bad.xml" >"$work/check-bad.txt" 2>&1
[ $? -ne 0 ] || fail "check of a worsened result exited 0"
grep -q "REGRESSION point 1 seed 2 .*relative_l2" "$work/check-bad.txt" || fail "check output: $(cat "$work/check-bad.txt")"
grep -q 'failures="1"' "$work/bad.xml" || fail "junit failure count"
python3 -c "import sys, xml.dom.minidom as m; m.parse(sys.argv[1])" "$work/bad.xml" || fail "junit is not XML"

# --- a projector-design point equals hcsl simulate + reconstruct of the same design written out ---
cat >"$work/design.json" <<JSON
{ "scene": "$src/scenes/thesis/red-cyan-planes-32.json",
  "points": [ { "projector.design.grating.grooves_per_mm": 600, "projector.design.slit.width_um": 25 } ],
  "seeds": [5] }
JSON
"$hcsl" -q study "$work/design.json" -o "$work/design" --no-plots >/dev/null || fail "design study exit code"
mkdir -p "$work/copy/thesis" "$work/copy/optics"
cp "$src/scenes/thesis/red-cyan-planes-32.json" "$work/copy/thesis/"
sed -e 's/"grooves_per_mm": 300/"grooves_per_mm": 600/; s/"width_um": 50/"width_um": 25/' \
  "$src/scenes/optics/thesis-projector.json" >"$work/copy/optics/thesis-projector.json"
grep -q '"grooves_per_mm": 600' "$work/copy/optics/thesis-projector.json" || fail "design: projector copy"
"$hcsl" -q simulate "$work/copy/thesis/red-cyan-planes-32.json" --seed 5 -o "$work/copy/cap" >/dev/null || fail "design: simulate"
"$hcsl" -q reconstruct "$work/copy/cap" -o "$work/copy/rec" --no-unmix >/dev/null || fail "design: reconstruct"
python3 - "$work/design/results.json" "$work/copy/rec/evaluation.json" <<'PY' || fail "design: study figures differ from simulate + reconstruct"
import json, sys
row = json.load(open(sys.argv[1]))["rows"][0]["figures"]
ok = True
for e in json.load(open(sys.argv[2])):
    study, cli = row[e["set"] + ".relative_l2"], e["metrics"]["relative_l2"]
    print(f"set {e['set']}: study {study!r}, simulate + reconstruct {cli!r}")
    ok = ok and abs(study - cli) <= 1e-12 * abs(cli)
sys.exit(0 if ok else 1)
PY

# --- --shard for hcsl dataset vehicles and hcsl classify sweep ---
"$hcsl" -q dataset vehicles --per-class 10 --size 16 -o "$work/ds" >/dev/null || fail "dataset exit code"
for k in 1 2 3; do
  "$hcsl" -q dataset vehicles --per-class 10 --size 16 --shard "$k/3" -o "$work/ds$k" >/dev/null || fail "dataset shard $k/3 exit code"
done
whole_n=$(cd "$work/ds" && find . -name '*.png' | wc -l)
shard_n=$(cd "$work" && find ds1 ds2 ds3 -name '*.png' | wc -l)
[ "$whole_n" -eq 30 ] && [ "$shard_n" -eq 30 ] || fail "dataset shards: $shard_n images, whole set $whole_n"
for k in 1 2 3; do
  (cd "$work/ds$k" && find . -name '*.png') | while read -r f; do
    cmp -s "$work/ds$k/$f" "$work/ds/$f" || echo "differs $f"
  done
done | grep -q differs && fail "dataset shards: an image differs from the whole set's"
grep -q '"shard": "2/3"' "$work/ds2/dataset.json" || fail "dataset shard: dataset.json names the shard"
"$hcsl" -q study merge "$work/ds3" "$work/ds1" "$work/ds2" -o "$work/ds-merged" >/dev/null || fail "dataset merge exit code"
diff -r "$work/ds" "$work/ds-merged" >/dev/null || fail "dataset merge: not the whole set's files ($(diff -rq "$work/ds" "$work/ds-merged" | head -2))"
ANY_LINES=0 check_cli_error dataset-merge-missing "shard 2/3 is missing" "$work/out-dsm" "$work" -- \
  "$hcsl" -q study merge "$work/ds1" "$work/ds3" -o "$work/out-dsm"
ANY_LINES=0 check_cli_error dataset-merge-twice "shard 1/3 is given twice" "$work/out-dsm" "$work" -- \
  "$hcsl" -q study merge "$work/ds1" "$work/ds1" "$work/ds2" "$work/ds3" -o "$work/out-dsm"
"$hcsl" -q dataset vehicles --per-class 10 --size 16 --seed 7 --shard 2/3 -o "$work/ds2-seed7" >/dev/null || fail "dataset shard seed 7"
ANY_LINES=0 check_cli_error dataset-merge-other-run "generator: differs from .*: the directories are not shards of one run" "$work/out-dsm" "$work" -- \
  "$hcsl" -q study merge "$work/ds1" "$work/ds2-seed7" "$work/ds3" -o "$work/out-dsm"
ANY_LINES=0 check_cli_error dataset-shard-3-2 "--shard: expected K/N.*got 3/2" "$work/out-ds" "$work" -- \
  "$hcsl" -q dataset vehicles --per-class 2 --size 16 --shard 3/2 -o "$work/out-ds"
sweep=(classify sweep "$work/ds" --fractions 0.1,0.3 --hidden 4 --repeats 2)
"$hcsl" -q "${sweep[@]}" -o "$work/cs" >/dev/null || fail "classify sweep exit code"
for k in 1 2; do
  "$hcsl" -q "${sweep[@]}" --shard "$k/2" -o "$work/cs$k" >/dev/null || fail "classify sweep shard $k/2 exit code"
done
sort <(tail -n +2 "$work/cs/sweep.csv") >"$work/cs.sorted"
sort <(tail -n +2 "$work/cs1/sweep.csv") <(tail -n +2 "$work/cs2/sweep.csv") >"$work/cs12.sorted"
cmp -s "$work/cs.sorted" "$work/cs12.sorted" || fail "classify sweep: the shards' rows are not the whole sweep's rows"
[ "$(wc -l <"$work/cs1/sweep.csv")" -lt "$(wc -l <"$work/cs/sweep.csv")" ] || fail "classify shard 1/2 ran everything"
"$hcsl" -q study merge "$work/cs2" "$work/cs1" -o "$work/cs-merged" >/dev/null || fail "classify sweep merge exit code"
for f in sweep.csv sweep.json sweep.txt; do
  cmp -s "$work/cs/$f" "$work/cs-merged/$f" || fail "classify sweep merge: $f differs from the single run"
done
ANY_LINES=0 check_cli_error merge-mixed-kinds "is a dataset output, .* a classify sweep output" "$work/out-csm" "$work" -- \
  "$hcsl" -q study merge "$work/cs1" "$work/ds2" -o "$work/out-csm"
ANY_LINES=0 check_cli_error merge-not-an-output "not a shard output" "$work/out-csm" "$work" -- \
  "$hcsl" -q study merge "$work/cs1" "$src/scenes" -o "$work/out-csm"

# --- GNU parallel (docs/cluster.md): three study shards as parallel jobs, then one merge ---
if command -v parallel >/dev/null; then
  parallel --will-cite -j 2 "$hcsl" -q --threads 1 study "$work/s.json" -o "$work/gnu{}" --shard {}/3 --no-plots ::: 1 2 3 >/dev/null ||
    fail "GNU parallel: a shard failed"
  "$hcsl" -q study merge "$work"/gnu1 "$work"/gnu2 "$work"/gnu3 -o "$work/gnu" --no-plots >/dev/null || fail "GNU parallel merge"
  for f in results.csv results.json summary.txt pareto.csv; do
    cmp -s "$work/whole/$f" "$work/gnu/$f" || fail "GNU parallel: merged $f differs from the single run"
  done
else
  echo "skip GNU parallel: not installed (tools/install-deps.sh installs it)"
fi
ANY_LINES=0 check_cli_error classify-shard-0-0 "--shard: expected K/N.*got 0/0" "$work/out-cs" "$work" -- \
  "$hcsl" -q "${sweep[@]}" --shard 0/0 -o "$work/out-cs"

# --- a classification study: a point equals hcsl dataset + classify train + classify test ---
cat >"$work/cls.json" <<'JSON'
{ "classification": {
    "dataset": { "kind": "chips", "per_class": 20, "size": 16, "seed": 3 },
    "classifier": { "fraction": 0.1, "hidden": 6 },
    "test": { "snr_db": 20 } },
  "parameters": { "classifier.fraction": [0.05, 0.2] },
  "seeds": [4] }
JSON
"$hcsl" -q study "$work/cls.json" -o "$work/cls" --no-plots >/dev/null || fail "classification study exit code"
"$hcsl" -q dataset vehicles --per-class 20 --size 16 --seed 3 -o "$work/cls-ds" >/dev/null || fail "cls dataset"
"$hcsl" -q classify train "$work/cls-ds" --fraction 0.2 --hidden 6 --seed 4 -o "$work/cls-m" >/dev/null || fail "cls train"
"$hcsl" -q classify test "$work/cls-m" "$work/cls-ds" --snr-db 20 --noise-seed 1004 -o "$work/cls-t" >/dev/null || fail "cls test"
python3 - "$work/cls/results.json" "$work/cls-t/results.json" <<'PY' || fail "classification study point differs from classify train + test"
import json, sys
rows = json.load(open(sys.argv[1]))["rows"]
row = [r for r in rows if r["point"] == 1][0]["figures"]
cli = json.load(open(sys.argv[2]))
print("study", row["classification_accuracy"], row["smashed_filter.classification_accuracy"],
      "cli", cli["network"]["accuracy"], cli["smashed_filter"]["accuracy"])
sys.exit(0 if row["classification_accuracy"] == cli["network"]["accuracy"] and
         row["smashed_filter.classification_accuracy"] == cli["smashed_filter"]["accuracy"] else 1)
PY
sed -e 's/"seeds": \[4\]/"figures": ["relative_l2"]/' "$work/cls.json" >"$work/cls-bad.json"
expect_error cls-figure "relative_l2.*cannot be produced by this set-up: a classification study" "$work/cls-bad.json"
sed -e 's/"hidden": 6/"hiden": 6/' "$work/cls.json" >"$work/cls-typo.json"
expect_error cls-typo "classification.classifier.hiden: unknown key .did you mean 'hidden'" "$work/cls-typo.json"
sed -e 's/"classifier.fraction"/"solver.name"/; s/\[0.05, 0.2\]/["l1"]/' "$work/cls.json" >"$work/cls-key.json"
expect_error cls-key "'solver.name' does not apply to a classification set-up" "$work/cls-key.json"

[ "$failures" -eq 0 ] && echo "all study CLI checks passed"
exit "$failures"
