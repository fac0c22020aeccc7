#!/usr/bin/env bash
# Runs fuzz targets one after another for SECONDS each (default 240) and prints, per target, the
# seconds, executions and corpus size libFuzzer reports. Usage: fuzz/scripts/run.sh [SECONDS] TARGET...
# Build first (`cargo +nightly fuzz build -a`, from fuzz/ or the root): the binaries are run
# directly, so editing the library during a run does not rebuild under it.
# Logs go to fuzz/logs/<target>.log; crashing inputs to fuzz/artifacts/<target>/.
set -u
cd "$(dirname "$0")/../.."
secs=${1:-240}
shift
bin=fuzz/target/x86_64-unknown-linux-gnu/release
mkdir -p fuzz/logs
for t in "$@"; do
  mkdir -p "fuzz/artifacts/$t" "fuzz/corpus/$t"
  "$bin/$t" -artifact_prefix="fuzz/artifacts/$t/" -max_total_time="$secs" -rss_limit_mb=2048 \
    -timeout=10 -print_final_stats=1 "fuzz/corpus/$t" >"fuzz/logs/$t.log" 2>&1
  rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "fuzz/logs/$t.log" | grep -o '[0-9]*$')
  took=$(grep -o 'Done [0-9]* runs in [0-9]* second' "fuzz/logs/$t.log" | grep -o 'in [0-9]*' | grep -o '[0-9]*')
  corpus=$(ls "fuzz/corpus/$t" | wc -l)
  echo "$t rc=$rc seconds=${took:-?} runs=${runs:-?} corpus=$corpus"
done
