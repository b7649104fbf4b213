#!/usr/bin/env bash
# One point of a sam campaign per task of a SLURM array job: campaign.sh submits it.
# By hand: sbatch --array=0-(N-1) scripts/slurm/campaign.sbatch CAMPAIGN [sam campaign run options]
# Edit the resources below for your cluster (they hold for every point).
#SBATCH --job-name=sam-campaign
#SBATCH --time=02:00:00
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --signal=B:USR1@120
#SBATCH --requeue
#SBATCH --open-mode=append
set -u
config=$1
shift
export NUMBA_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
export NUMBA_CACHE_DIR=${NUMBA_CACHE_DIR:-$(dirname "$config")/.numba-cache}
echo "sam campaign task $SLURM_ARRAY_TASK_ID on $(hostname), restart ${SLURM_RESTART_COUNT:-0}"
# a finished point is skipped, a checkpointed one resumed: a requeued task continues
"${SAM:-sam}" campaign run -c "$config" --task slurm "$@" &
pid=$!
trap 'kill -USR1 $pid 2>/dev/null' USR1 TERM  # SLURM's warning before the time limit: pass it on
status=0
wait $pid || status=$?
while kill -0 $pid 2>/dev/null; do status=0; wait $pid || status=$?; done
if [ "$status" -eq 130 ] && [ -n "${SLURM_JOB_ID:-}" ]; then
  scontrol requeue "$SLURM_JOB_ID" 2>/dev/null  # stopped with its work kept: run again
fi
exit $status
