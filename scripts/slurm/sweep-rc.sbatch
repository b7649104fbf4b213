#!/usr/bin/env bash
# sam sweep-rc as a SLURM array job, one shard per task: submit.sh submits it.
# By hand: sbatch --array=1-N scripts/slurm/sweep-rc.sbatch CONFIG DIR [sam options]
# Edit the resources below for your cluster.
#SBATCH --job-name=sam-sweep-rc
#SBATCH --time=02:00:00
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --signal=B:USR1@120
#SBATCH --requeue
#SBATCH --open-mode=append
exec "${SAM_SCRIPTS:-$SLURM_SUBMIT_DIR/scripts/slurm}/shard.sh" sweep-rc "$@"
