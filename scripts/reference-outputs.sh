#!/usr/bin/env bash
# Reference outputs of the command line, for checking that a refactoring changes no result.
#
#   scripts/reference-outputs.sh BUILD_DIR OUT_DIR          write every output into OUT_DIR
#   scripts/reference-outputs.sh --compare DIR_A DIR_B      cmp every file of A with B
#
# The run simulates five demonstrations (wrist seed 1, pot seed 2, mug, container,
# hypertonic), computes boundaries and landmarks on them, maps wrist -> pot and
# container -> mug with the recommended preset and the paper preset (--allow-folds), each
# with --export, and applies every mapping with --clamp. --compare compares every file
# byte for byte, except the report.json files, which are compared with their timing fields
# ("seconds", "*_seconds", "eval_*_us") removed. It prints one line per differing file and
# exits 1 when any differs.
set -euo pipefail

if [[ "${1:-}" == "--compare" ]]; then
  a=$2 b=$3 status=0 count=0
  strip() {
    python3 - "$1" <<'EOF'
import json, sys
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items()
                if not (k == "seconds" or k.endswith("_seconds") or
                        (k.startswith("eval_") and k.endswith("_us")))}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o
print(json.dumps(strip(json.load(open(sys.argv[1]))), indent=1, sort_keys=True))
EOF
  }
  while IFS= read -r f; do
    count=$((count + 1))
    if [[ ! -f "$b/$f" ]]; then
      echo "missing in $b: $f"
      status=1
    elif [[ "$(basename "$f")" == report.json || "$(basename "$f")" == *_report.json ]]; then
      if ! cmp -s <(strip "$a/$f") <(strip "$b/$f"); then
        echo "differs (timings removed): $f"
        status=1
      fi
    elif [[ "$(basename "$f")" == log.txt ]]; then
      # Console output: its times ("(0.59 s)", "1.11 us") are not compared.
      if ! cmp -s <(sed -E 's/[0-9.]+ (s|us)\b/T \1/g' "$a/$f") \
                  <(sed -E 's/[0-9.]+ (s|us)\b/T \1/g' "$b/$f"); then
        echo "differs (times removed): $f"
        status=1
      fi
    elif ! cmp -s "$a/$f" "$b/$f"; then
      echo "differs: $f"
      status=1
    fi
  done < <(cd "$a" && find . -type f | sort)
  extra=$(comm -13 <(cd "$a" && find . -type f | sort) <(cd "$b" && find . -type f | sort))
  if [[ -n "$extra" ]]; then
    echo "only in $b: $extra"
    status=1
  fi
  echo "compared $count files: $([[ $status == 0 ]] && echo identical || echo DIFFERENT)"
  exit $status
fi

build=$(realpath "$1")
out=$2
mkdir -p "$out"
out=$(realpath "$out")
ws="$build/bin/workspan"
cd "$out"
log=log.txt
: > $log
run() {
  echo "\$ workspan $*" >> $log
  "$ws" "$@" >> $log 2>&1 || echo "exit $?" >> $log
}

run simulate --scenario wrist --seed 1 -o wrist.csv --truth wrist_truth.ply
run simulate --scenario pot --seed 2 -o pot.csv --truth pot_truth.ply
run simulate --scenario mug --seed 3 -o mug.csv --truth mug_truth.ply
run simulate --scenario container --seed 4 -o container.csv --truth container_truth.ply
run simulate --scenario hypertonic --seed 5 -o hypertonic.csv --truth hypertonic_truth.ply

for s in wrist pot mug container hypertonic; do
  for m in convex slices alpha-wrap; do
    run boundary --method $m --in $s.csv -o ${s}_$m.ply --report ${s}_${m}_report.json
  done
done
run landmarks --master wrist_convex.ply --slave pot_convex.ply --method fibonacci -o lm_wp.csv --rays lm_wp_rays.ply \
  --report lm_wp_report.json
run landmarks --master container_slices.ply --slave mug_slices.ply --method paper-rays \
  --centre median -o lm_cm.csv --rays lm_cm_rays.ply --report lm_cm_report.json
run landmarks --master hypertonic_alpha-wrap.ply --slave mug_alpha-wrap.ply --method angle-matched \
  -o lm_hm.csv --rays lm_hm_rays.ply --report lm_hm_report.json

run map --master wrist.csv --slave pot.csv -o wp_rec.json --export wp_rec
run map --master wrist.csv --slave pot.csv -o wp_paper.json --export wp_paper --preset paper \
  --allow-folds
run map --master container.csv --slave mug.csv -o cm_rec.json --export cm_rec
run map --master container.csv --slave mug.csv -o cm_paper.json --export cm_paper --preset paper \
  --allow-folds
run map --master hypertonic.csv --slave mug.csv -o hm_wrap.json --export hm_wrap \
  --boundary alpha-wrap --model flow
run map --master hypertonic.csv --slave-boundary mug_truth.ply -o hm_given.json
# The radial model on alpha wraps: the star-shaped check of both boundaries.
run map --master hypertonic.csv --slave mug.csv -o hm_star.json --export hm_star --boundary alpha-wrap
run map --master wrist.csv --slave pot.csv -o wp_star.json --export wp_star --boundary alpha-wrap

for m in wp_rec wp_paper cm_rec cm_paper hm_wrap hm_given hm_star wp_star; do
  master=wrist.csv
  [[ $m == cm_* ]] && master=container.csv
  [[ $m == hm_* ]] && master=hypertonic.csv
  [[ -f $m.json ]] || continue
  run apply $m.json --in $master -o ${m}_applied.csv --clamp
done
echo "wrote $(find . -type f | wc -l) files into $out"
