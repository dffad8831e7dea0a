#!/usr/bin/env bash
# Run the libFuzzer targets of tests/fuzz one after the other (`make fuzz`).
#   scripts/fuzz.sh BUILD OUT SECONDS [TARGET...]
# BUILD is the WORKSPAN_FUZZ=ON build folder (its fuzz/ holds fuzz_<target>), OUT receives per
# target the new corpus entries (OUT/corpus/<target>), crash, timeout and out-of-memory inputs
# (OUT/crashes/<target>/) and the log (OUT/logs/<target>.log). The seeds and the dictionary come
# from tests/fuzz/. Ends with one line per target: executions, seconds, coverage, crashes; exits
# 1 when any target found one.
set -uo pipefail
cd "$(dirname "$0")/.."
build=$1 out=$2 seconds=$3
shift 3
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(csv xyz ply_points pcd ply_mesh off obj stl_ascii stl_binary gltf glb mapping_file
           mapping_eval filter_spec)
fi
# Leaks are findings too, except inside the system libraries PCL's filter plugin loads (the
# filter_spec target's pcl backend). Sanitizer reports go to OUT/logs/<target>.sanitizer.<pid>
# (printed below) instead of stderr.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp}
summary=()
failed=0
for t in "${targets[@]}"; do
  exe=$build/fuzz/fuzz_$t
  [ -x "$exe" ] || { echo "fuzz: $exe is not built (make fuzz-build)" >&2; exit 2; }
  mkdir -p "$out/corpus/$t" "$out/crashes/$t" "$out/logs"
  log=$out/logs/$t.log
  echo "== fuzz_$t: $seconds s (log: $log)"
  start=$(date +%s)
  rm -f "$out/logs/$t.sanitizer".*
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:log_path=$out/logs/$t.sanitizer} \
  UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:log_path=$out/logs/$t.sanitizer} \
  "$exe" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
    -dict="tests/fuzz/dict/$t.dict" -artifact_prefix="$out/crashes/$t/" \
    "$out/corpus/$t" "tests/fuzz/corpus/$t" > "$log" 2>&1
  rc=$?
  elapsed=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  # A crash can lose the final statistics: the last status line's count is then the figure (a
  # lower bound).
  [ -n "$execs" ] || execs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#')
  cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1)
  crashes=$(find "$out/crashes/$t" -type f | wc -l)
  line=$(printf '%-13s execs %-10s seconds %-5s %-22s crashes %s (exit %s)' "$t" "${execs:-?}" \
         "$elapsed" "${cov:-cov: ?}" "$crashes" "$rc")
  echo "$line"
  summary+=("$line")
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    failed=1
    cat "$out/logs/$t.sanitizer".* 2>/dev/null | grep -E '(ERROR|SUMMARY|runtime error)' | head -5
    grep -E '^(==[0-9]+==|SUMMARY|.*runtime error)' "$log" | head -5
  fi
done
echo "== fuzz summary ($seconds s a target; crash inputs under $out/crashes/)"
printf '%s\n' "${summary[@]}"
exit $failed
