#!/usr/bin/env bash
# The merge step of a sharded sweep: `verify merge` on $FXT_OUT/shard_0.json ..
# shard_{N-1}.json into one certificate, $FXT_CERT (default $FXT_OUT/certificate.json).
# Submit it with --dependency=afterok:<array job id> (submit.sh does), so that it runs
# only once every shard of certify.sbatch succeeded.
#
# Configuration: environment variables, as for certify.sbatch:
#   FXT_VERIFY, FXT_OUT, FXT_SHARDS (required), FXT_CERT (optional).
#
# The job succeeds when the merged certificate was written, whatever its verdict; the
# verdict (`ok` in the certificate) is printed to the job's log. It fails on any error
# (a missing shard, shards of different sweeps, a changed gain file).
#SBATCH --job-name=fxt-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
set -euo pipefail

: "${FXT_VERIFY:?set FXT_VERIFY to the verify binary}"
: "${FXT_OUT:?set FXT_OUT to the output directory}"
: "${FXT_SHARDS:?set FXT_SHARDS to the number of shards N}"
cert=${FXT_CERT:-$FXT_OUT/certificate.json}
# Every shard of this sweep by name (not a glob: stale files of another N are not taken,
# and a missing shard is an error).
shards=()
for ((i = 0; i < FXT_SHARDS; i++)); do
  shards+=("$FXT_OUT/shard_${i}.json")
done
rm -f "$cert"
set +e
"$FXT_VERIFY" merge "${shards[@]}" --out "$cert"
rc=$?
set -e
if [[ $rc == 0 ]]; then
  echo "verdict: PASS ($cert)"
elif [[ $rc == 1 && -s $cert ]]; then
  echo "verdict: FAIL ($cert; see its \"failures\")"
else
  echo "error: verify merge failed (exit $rc) without writing $cert" >&2
  exit "$rc"
fi
