#!/usr/bin/env bash
# Gather a campaign's table once its array job has ended (campaign.sh submits it).
# Usage: sbatch --dependency=afterany:ARRAY scripts/slurm/gather.sbatch CAMPAIGN TABLE
#SBATCH --job-name=sam-gather
#SBATCH --time=00:30:00
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
exec "${SAM:-sam}" campaign gather -c "$1" -o "$2" --force
