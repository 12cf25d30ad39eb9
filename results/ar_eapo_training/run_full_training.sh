#!/usr/bin/env bash
# The full AR-EAPO runs of results/ar_eapo_training/README.md: pendubot, then acrobot, one at
# a time (the machine's two cores are shared), each to its config's total_timesteps, at nice 19,
# one XLA thread, progress lines appended to RUNS/<robot>.log.
#
#     results/ar_eapo_training/run_full_training.sh RUNS_DIR [robot ...]
#
# Resumable: run the same command again after an interruption; a robot with a checkpoint
# continues from its latest one, a finished robot is skipped. A run stopped with SIGTERM
# or Ctrl-C (it saves a checkpoint) ends this script instead of starting the next robot.
set -u
runs=${1:?usage: run_full_training.sh RUNS_DIR [robot ...]}
shift
robots=${*:-pendubot acrobot}
cd "$(dirname "$0")/../.."
export PYTHONPATH=$PWD
mkdir -p "$runs"
latest() {  # steps of the latest trainer checkpoint of run folder $1 (0 if none)
  ls "$1"/checkpoints/trainer_*_steps.npz 2>/dev/null \
    | sed 's/.*trainer_\([0-9]*\)_steps\.npz/\1/' | sort -n | tail -1 | grep . || echo 0
}
for robot in $robots; do
  config=configs/ar_eapo_${robot}_v3.yaml
  out=$runs/$robot
  total=$(python -c "import yaml; print(yaml.safe_load(open('$config'))['total_timesteps'])")
  if [ "$(latest "$out")" -ge "$total" ]; then
    echo "$robot: done ($(latest "$out") steps)"
    continue
  fi
  resume=()
  if [ "$(latest "$out")" -gt 0 ]; then resume=(--resume "$out"); fi
  echo "[$(date '+%F %T')] $robot: commit $(git rev-parse --short HEAD), from $(latest "$out") steps" \
    >> "$runs/$robot.log"
  nice -n 19 python scripts/train_ar_eapo.py --config "$config" --out "$out" "${resume[@]}" \
    --no-progress --single-thread >> "$runs/$robot.log" 2>&1 || exit $?
  if [ "$(latest "$out")" -lt "$total" ]; then
    echo "$robot: stopped at $(latest "$out") steps; run this script again to resume"
    exit 0
  fi
done
