#!/usr/bin/env bash
# Submit a sam campaign as one array job, a task per point, and the gather
# that runs after it (after any end: points that failed are listed in the
# table, not lost); prints the job ids. The table is DIR/table.h5 (and .csv)
# unless given, DIR being the campaign's output.dir.
# Usage: scripts/slurm/campaign.sh CAMPAIGN [TABLE [sam campaign run options]]
# Environment: SAM (the sam command, default sam), NUMBA_CACHE_DIR.
set -euo pipefail
config=$1
here=$(cd "$(dirname "$0")" && pwd)
export SAM=${SAM:-sam}
shown=$("$SAM" campaign show -c "$config")              # first line: "CAMPAIGN: N points of sam KIND -> DIR"
head=${shown%%$'\n'*}
n=$(sed -nE 's/.*: ([0-9]+) points of .*/\1/p' <<< "$head")
dir=$(sed -nE 's/.* -> (.*)$/\1/p' <<< "$head")
table=${2:-$dir/table.h5}
shift $(( $# < 2 ? $# : 2 ))
mkdir -p "$dir/logs"
array=$(sbatch --parsable --array=0-$((n - 1)) --output="$dir/logs/%x_%A_%a.out" "$here/campaign.sbatch" "$config" "$@")
array=${array%%;*}
gather=$(sbatch --parsable --dependency=afterany:"$array" --output="$dir/logs/%x_%j.out" "$here/gather.sbatch" "$config" "$table")
gather=${gather%%;*}
echo "array $array, gather $gather: $n points -> $table"
