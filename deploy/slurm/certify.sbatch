#!/usr/bin/env bash
# One shard of a `verify certify` sweep per Slurm array task: task i of an array 0..N-1
# runs `verify certify --shard i/N` and writes $FXT_OUT/shard_i.json. merge.sbatch, submitted
# with --dependency=afterok on this array, recombines the shards. submit.sh submits both.
#
# Configuration: environment variables (sbatch passes the submitting environment on):
#   FXT_VERIFY   path of the `verify` binary, readable on every node (required)
#   FXT_GAINS    gain file, absolute path readable on every node (required)
#   FXT_OUT      output directory, shared by all nodes (required)
#   FXT_SHARDS   N, the number of shards = array tasks (required; the array must be 0-(N-1))
#   FXT_MODEL    model name (default paper_robot)
#   FXT_SAMPLES  runs in the whole sweep (default 64)
#   FXT_SEED     seed of the sample generator (default 1)
#   FXT_THREADS  threads per task (default $SLURM_CPUS_PER_TASK, else 1)
# Script arguments are passed on to every `verify certify` (e.g. --scenario s.toml --budget 3).
#
# The task succeeds when its shard certificate was written, whatever the verdict of the
# shard (`verify certify` exits 1 on a failing certificate, 2 on an error); the verdict of the sweep is
# the merged certificate's `ok`. It fails on any error, so the merge never runs on an
# incomplete set of shards.
#SBATCH --job-name=fxt-certify
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=0-<N-1> (or use submit.sh)}"
: "${FXT_VERIFY:?set FXT_VERIFY to the verify binary}"
: "${FXT_GAINS:?set FXT_GAINS to the gain file}"
: "${FXT_OUT:?set FXT_OUT to the output directory}"
: "${FXT_SHARDS:?set FXT_SHARDS to the number of shards N}"
model=${FXT_MODEL:-paper_robot}
samples=${FXT_SAMPLES:-64}
seed=${FXT_SEED:-1}
n=$FXT_SHARDS
i=$SLURM_ARRAY_TASK_ID

# The array must be exactly 0..N-1, or shards would be missing or run twice.
if [[ -n ${SLURM_ARRAY_TASK_COUNT:-} ]] && {
  [[ $SLURM_ARRAY_TASK_COUNT != "$n" ]] || [[ ${SLURM_ARRAY_TASK_MIN:-0} != 0 ]] ||
    [[ ${SLURM_ARRAY_TASK_MAX:-$((n - 1))} != $((n - 1)) ]]
}; then
  echo "error: array ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} (${SLURM_ARRAY_TASK_COUNT} tasks) does not match FXT_SHARDS=$n: submit with --array=0-$((n - 1))" >&2
  exit 2
fi

export RAYON_NUM_THREADS=${FXT_THREADS:-${SLURM_CPUS_PER_TASK:-1}}
shard="$FXT_OUT/shard_${i}.json"
mkdir -p "$FXT_OUT"
rm -f "$shard"
echo "shard $i/$n of $samples samples (seed $seed, model $model, gains $FXT_GAINS) on $(hostname -s), $RAYON_NUM_THREADS thread(s)"
set +e
"$FXT_VERIFY" certify --model "$model" --gains "$FXT_GAINS" --samples "$samples" --seed "$seed" \
  --shard "${i}/${n}" --out "$shard" "$@"
rc=$?
set -e
if [[ $rc == 0 ]]; then
  echo "shard $i/$n written: $shard (shard verdict PASS)"
elif [[ $rc == 1 && -s $shard ]]; then
  echo "shard $i/$n written: $shard (shard verdict FAIL; the merged certificate decides)"
else
  echo "error: verify certify failed (exit $rc) without writing $shard" >&2
  exit "$rc"
fi
