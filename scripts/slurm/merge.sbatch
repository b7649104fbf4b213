#!/usr/bin/env bash
# Merge the N shards in DIR/shards into OUT, once the array job is done
# (submit.sh submits it with --dependency=afterok on the array).
# By hand: sbatch --dependency=afterok:ARRAY scripts/slurm/merge.sbatch DIR N OUT
#SBATCH --job-name=sam-merge
#SBATCH --time=00:30:00
#SBATCH --cpus-per-task=1
#SBATCH --mem=8G
set -eu
dir=$1 n=$2 out=$3
exec "${SAM:-sam}" merge "$dir"/shards/shard_*_of_"$n".h5 -o "$out" --force
