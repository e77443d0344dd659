#!/usr/bin/env bash
# Runs the command list of the "identical output" check on one checkout of FXT and writes
# each command's JSON (and the main job's files) into OUT, normalised: wall times removed,
# the checkout's absolute path replaced by <ROOT>.
#
#   tests/compare/outputs.sh CHECKOUT OUT
#
# The binaries are built from CHECKOUT with the models of model/ plus SPART's KUKA iiwa
# (fixed base, gravity) as `iiwa_gravity`, in release mode without LTO (faster to build;
# the arithmetic, and so every number, is the same). compare-outputs.sh runs this on two
# revisions and diffs the results.
set -euo pipefail
root="$(cd "$1" && pwd)"
out="$(mkdir -p "$2" && cd "$2" && pwd)"
models="${COMPARE_MODELS_DIR:-$out/.models}"
mkdir -p "$models"
# Files are replaced only when their contents differ, so that an unchanged model folder
# does not make cargo regenerate (and recompile) the models.
put() { cmp -s "$1" "$2" || cp "$1" "$2"; }
for f in "$root"/model/*.toml "$root"/model/*.urdf "$root/tests/models/spart/kuka_iiwa.urdf"; do
  put "$f" "$models/$(basename "$f")"
done
printf 'urdf = "kuka_iiwa.urdf"\nbase = "fixed"\ngravity = [0.0, 0.0, -9.81]\n' > "$out/.iiwa.toml"
put "$out/.iiwa.toml" "$models/iiwa_gravity.toml"
rm -f "$out/.iiwa.toml"

export FXT_MODEL_DIR="$models"
export CARGO_TARGET_DIR="${COMPARE_TARGET_DIR:-$root/target/compare}"
export CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16
(cd "$root" && cargo build --release -q --bin verify)
# One path for the binary in every run: synthesised gain files name it in their header,
# and their hash covers that header.
verify="${COMPARE_BIN:-/tmp/fxt-compare/verify}"
mkdir -p "$(dirname "$verify")"
cp "$CARGO_TARGET_DIR/release/verify" "$verify"

normalise() { python3 "$(dirname "$0")/normalise.py" "$root" "$out"; }
# run NAME ARGS...: `verify ARGS` from the checkout's root; its stdout (JSON) normalised into
# OUT/NAME.json, its exit status into OUT/NAME.status.
run() {
  local name="$1"; shift
  local status=0
  (cd "$root" && "$verify" "$@" 2> "$out/$name.stderr") > "$out/$name.raw" || status=$?
  echo "$status" > "$out/$name.status"
  normalise < "$out/$name.raw" > "$out/$name.json" || cp "$out/$name.raw" "$out/$name.json"
  # Error messages are compared too (progress bars are not drawn: stderr is no terminal).
  sed -i "s#$root#<ROOT>#g; s#$out#<OUT>#g" "$out/$name.stderr"
  rm -f "$out/$name.raw"
}
tmp="$out/.files"
mkdir -p "$tmp"
q7=0.1,-0.2,0.3,-0.4,0.5,-0.6,0.7

run dynamics_paper dynamics --model paper_robot --q 0,0.3,-0.3 --qd 0.1,0.2,0.3 --json
run dynamics_iiwa dynamics --model iiwa_gravity --q $q7 --qd $q7 --json
run check_table2 check --model paper_robot --gains verify/gains/paper_table2.toml --json
run check_synth check --model paper_robot --gains verify/gains/synthesized_3s.toml --budget 3 --accuracy 1e-3 --json
run check_flags check --gains verify/gains/synthesized_3s.toml --gamma0 0.4 --t-max 20 --t-rate-max 5,6,7 --torque-limit urdf --json
run synth_paper synthesize --model paper_robot --budget 3 --accuracy 1e-3 --samples 8 --out "$tmp/synth_paper.toml" --json
run synth_iiwa synthesize --model iiwa_gravity --budget 5 --accuracy 1e-3 --samples 8 --rounds 3 --out "$tmp/synth_iiwa.toml" --json
run certify_paper certify --model paper_robot --gains verify/gains/synthesized_3s.toml --samples 16 --out "$tmp/cert_paper.json" --json
run certify_paper_eps certify --model paper_robot --gains verify/gains/synthesized_3s.toml --epsilon 0.2 --confidence 0.9 --seed 7 --horizon scenario --duration 4 --settled-dt 0 --out "$tmp/cert_eps.json" --json
run certify_shard0 certify --model paper_robot --gains verify/gains/paper_table2.toml --samples 12 --shard 0/2 --out "$tmp/shard0.json" --json
run certify_shard1 certify --model paper_robot --gains verify/gains/paper_table2.toml --samples 12 --shard 1/2 --out "$tmp/shard1.json" --json
run merge merge "$tmp/shard0.json" "$tmp/shard1.json" --out "$tmp/merged.json" --json
if [ -f "$tmp/synth_iiwa.toml" ]; then
  run certify_iiwa certify --model iiwa_gravity --gains "$tmp/synth_iiwa.toml" --samples 8 --out "$tmp/cert_iiwa.json" --json
fi
run simulate_case1 simulate verify/scenarios/case1.toml --duration 5 --out "$tmp/case1" --json
run simulate_sampled simulate verify/scenarios/case1_sampled_estimated.toml --duration 3 --out "$tmp/sampled" --json
run simulate_iiwa simulate --model iiwa_gravity --duration 2 --out "$tmp/iiwa" --json
run reproduce_case3 reproduce --case 3 --json
run errors_model check --model nope --gains verify/gains/paper_table2.toml --json
run errors_shard certify --samples 4 --shard 3/2 --json
# The main job writes its results under out/ of the folder it runs in: a scratch folder.
job="$tmp/main_job"
rm -rf "$job" && mkdir -p "$job"
(cd "$job" && "$verify" > "$out/main_job.txt" 2>/dev/null; echo $? > "$out/main_job.status")
for f in certificate_table2.json synthesized_3s.certificate.json; do
  normalise < "$job/out/$f" > "$out/main_job_$f" || true
done
cp "$job/out/synthesized_3s.toml" "$out/main_job_synthesized_3s.toml" 2>/dev/null || true
sed -i -E "s#$root#<ROOT>#g; s#$out#<OUT>#g; s/[0-9]+(\.[0-9]+)? s after the build|[0-9.]+ s\b//g" "$out/main_job.txt"
rm -rf "$tmp/case1" "$tmp/sampled" "$tmp/iiwa"
echo "outputs of $root in $out"
