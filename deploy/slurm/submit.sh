#!/usr/bin/env bash
# Submits a sharded certificate sweep to Slurm: certify.sbatch as a job array of N shards,
# then merge.sbatch with --dependency=afterok on the array. Slurm does the scheduling.
#
#   FXT_GAINS=/shared/gains.toml FXT_OUT=/shared/run1 FXT_SHARDS=16 FXT_SAMPLES=10000 \
#     deploy/slurm/submit.sh [extra verify certify arguments, e.g. --scenario s.toml --budget 3]
#
# Environment (all paths must be visible on every node; they are made absolute here):
#   FXT_GAINS        gain file (required)
#   FXT_OUT          output directory: shard_i.json, certificate.json, logs/ (required)
#   FXT_SHARDS       number of shards = array tasks (default 4)
#   FXT_SAMPLES      runs in the whole sweep (default 64)
#   FXT_SEED         seed (default 1)
#   FXT_MODEL        model (default paper_robot)
#   FXT_VERIFY       the verify binary (default: `verify` on PATH)
#   FXT_CERT         merged certificate (default $FXT_OUT/certificate.json)
#   FXT_CPUS_PER_TASK  CPUs (and threads) per shard (default 1)
#   FXT_SBATCH_ARGS  extra sbatch options for both jobs, e.g. "--partition=cpu --account=me"
#   FXT_ARRAY_LIMIT  at most this many shards at once (sbatch --array=0-(N-1)%L; default none)
#
# Prints "<array job id> <merge job id>" on stdout (messages go to stderr).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
die() {
  echo "submit.sh: $*" >&2
  exit 2
}

: "${FXT_GAINS:?set FXT_GAINS to the gain file}"
: "${FXT_OUT:?set FXT_OUT to the output directory}"
export FXT_SHARDS=${FXT_SHARDS:-4}
export FXT_SAMPLES=${FXT_SAMPLES:-64}
export FXT_SEED=${FXT_SEED:-1}
export FXT_MODEL=${FXT_MODEL:-paper_robot}
cpus=${FXT_CPUS_PER_TASK:-1}
for v in FXT_SHARDS FXT_SAMPLES FXT_SEED cpus; do
  [[ ${!v} =~ ^[0-9]+$ ]] || die "$v=${!v} is not a non-negative integer"
done
((FXT_SHARDS >= 1)) || die "FXT_SHARDS must be at least 1"
((FXT_SAMPLES >= 1)) || die "FXT_SAMPLES must be at least 1"
((cpus >= 1)) || die "FXT_CPUS_PER_TASK must be at least 1"
((FXT_SHARDS <= FXT_SAMPLES)) || echo "submit.sh: note: more shards ($FXT_SHARDS) than samples ($FXT_SAMPLES): some shards are empty" >&2

# The wrapper owns these flags (`--epsilon` too: it sets the sample count). Every other
# flag is recorded in the shards, and `verify merge` re-runs the check with it.
for a in "$@"; do
  case $a in
  --model | --model=* | --gains | --gains=* | --samples | --samples=* | --seed | --seed=* | \
    --shard | --shard=* | --out | --out=* | --json | --epsilon | --epsilon=*)
    die "$a is set by the wrapper (FXT_MODEL, FXT_GAINS, FXT_SAMPLES, FXT_SEED, FXT_SHARDS, FXT_OUT)" ;;
  esac
done

if [[ -z ${FXT_VERIFY:-} ]]; then
  FXT_VERIFY=$(command -v verify) || die "no verify on PATH: set FXT_VERIFY"
fi
[[ -x $FXT_VERIFY ]] || die "FXT_VERIFY=$FXT_VERIFY is not executable"
[[ -f $FXT_GAINS ]] || die "FXT_GAINS=$FXT_GAINS is not a file"
mkdir -p "$FXT_OUT/logs"
# Absolute paths: jobs start in other directories, and the shards record the gain file's
# path, which the merge re-reads.
FXT_VERIFY=$(realpath "$FXT_VERIFY")
FXT_GAINS=$(realpath "$FXT_GAINS")
FXT_OUT=$(realpath "$FXT_OUT")
export FXT_VERIFY FXT_GAINS FXT_OUT
if [[ -n ${FXT_CERT:-} ]]; then
  mkdir -p "$(dirname "$FXT_CERT")"
  FXT_CERT=$(realpath "$FXT_CERT")
  export FXT_CERT
fi
extra=()
read -r -a extra <<<"${FXT_SBATCH_ARGS:-}"
range="0-$((FXT_SHARDS - 1))${FXT_ARRAY_LIMIT:+%$FXT_ARRAY_LIMIT}"

array=$(sbatch --parsable --export=ALL --array="$range" --cpus-per-task="$cpus" \
  --output="$FXT_OUT/logs/certify_%A_%a.out" "${extra[@]}" "$here/certify.sbatch" "$@")
array=${array%%;*} # "id;cluster" on federated clusters
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output="$FXT_OUT/logs/merge_%j.out" "${extra[@]}" "$here/merge.sbatch")
merge=${merge%%;*}
{
  echo "submitted: array job $array ($FXT_SHARDS shards of $FXT_SAMPLES samples, seed $FXT_SEED), merge job $merge (afterok:$array)"
  echo "shards: $FXT_OUT/shard_<i>.json; certificate: ${FXT_CERT:-$FXT_OUT/certificate.json}; logs: $FXT_OUT/logs/"
} >&2
echo "$array $merge"
