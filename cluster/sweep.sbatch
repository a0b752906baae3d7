#!/bin/bash
# The profile's sweep under SLURM, through the same Makefile: one srun step per drag run.
#
#   sbatch cluster/sweep.sbatch [PROFILE] [TARGET]     (from the repository root, after `make setup`;
#                                                       PROFILE=paper, TARGET=figures by default)
#
# Size the job with sbatch's own options, e.g. `sbatch -N 8 --time=24:00:00 cluster/sweep.sbatch paper`:
# one task per node below, each task one run with drag.threads cores (paper: auto, the task's --cpus-per-task). Runs checkpoint
# every drag.checkpoint_s of wall time (paper: 30 min), so a job that reaches its time limit loses at
# most that much of each run: this script queues its own successor (afterany) before it starts, the
# successor resumes every unfinished run from its checkpoint; a job that finishes (or fails) cancels
# its successor. Stop the chain with `scancel --name=intruder-drag`.
#SBATCH --job-name=intruder-drag
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=16
#SBATCH --time=24:00:00
#SBATCH --output=slurm-intruder-drag-%j.out
set -euo pipefail
PROFILE=${1:-paper}
TARGET=${2:-figures}
cd "${SLURM_SUBMIT_DIR:-.}"
make --no-print-directory config PROFILE="$PROFILE"
next=
if make --no-print-directory -q "_runs" PROFILE="$PROFILE" 2>/dev/null; then
  echo "every run of $PROFILE is done: making $TARGET"
else
  # the successor waits for this job to end, however it ends; it is only needed when this job is
  # stopped by its time limit (SIGTERM ends this script before the scancel below)
  limit=$(squeue -h -j "$SLURM_JOB_ID" -o %l)
  # a run whose checkpoints are further apart than the time limit would restart for ever
  .venv/bin/python - "$limit" "results/$PROFILE/config.json" <<'PY'
import json, sys
lim, cfg = sys.argv[1], json.load(open(sys.argv[2]))
ck = cfg["drag"]["checkpoint_s"]
if lim not in ("UNLIMITED", "INVALID"):
    d, _, hms = lim.rpartition("-")
    parts = [int(p) for p in hms.split(":")]
    parts = ([0] * (3 - len(parts)) + parts) if len(parts) > 1 else [0, parts[0], 0]  # "MM" alone is minutes
    secs = int(d or 0) * 86400 + parts[0] * 3600 + parts[1] * 60 + parts[2]
    if ck <= 0 or 2 * ck > secs:
        sys.exit(f"error: drag.checkpoint_s = {ck:g} s with a job time limit of {lim} ({secs} s): a run must "
                 f"checkpoint at least twice per job (allowed: 0 < checkpoint_s <= {secs // 2} s)")
PY
  next=$(sbatch --parsable --dependency=afterany:"$SLURM_JOB_ID" -N "$SLURM_JOB_NUM_NODES" --time="$limit" \
         "$0" "$PROFILE" "$TARGET")
  echo "queued successor job $next (resumes what this one does not finish)"
fi
threads=$(.venv/bin/python -c "import json; print(json.load(open('results/$PROFILE/config.json'))['drag']['threads'])")
set +e
make --no-print-directory -j "${SLURM_NTASKS:-1}" "$TARGET" PROFILE="$PROFILE" \
     BED_THREADS="$threads" RUN_PREFIX="srun --exclusive -N1 -n1 -c $threads"
rc=$?
# finished, or failed for a reason a rerun would meet again: no successor either way
[ -n "$next" ] && scancel "$next"
[ $rc -ne 0 ] && echo "error: make failed (exit $rc); see above, fix, and submit again (finished runs are kept)" >&2
exit $rc
