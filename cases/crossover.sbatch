#!/bin/bash
# One run of a crossover table per task of a SLURM job array (cases/crossover.py, docs/crossover.md):
#   python3 cases/crossover.py table runs/crossover          # prints the sbatch line with its --array range
#   sbatch --array=1-48 --output='runs/crossover/logs/slurm-%A_%a.log' cases/crossover.sbatch runs/crossover
#   python3 cases/crossover.py gather runs/crossover         # when the array is done
# Submit from the repository. Resubmitting the same array after a time-out continues the unfinished
# runs from their last completed step and skips the finished ones. Each task runs on one core.
#SBATCH --job-name=crossover
#SBATCH --cpus-per-task=1
#SBATCH --ntasks=1
#SBATCH --time=02:00:00
set -euo pipefail
: "${1:?usage: sbatch --array=1-N cases/crossover.sbatch FOLDER}"
: "${SLURM_ARRAY_TASK_ID:?submit as an array: sbatch --array=1-N cases/crossover.sbatch $1}"
cd "${SLURM_SUBMIT_DIR:-.}"
exec /usr/bin/python3 cases/crossover.py task "$1" "$SLURM_ARRAY_TASK_ID"
