#!/usr/bin/env bash
# Plant, one at a time, the defects that once passed the whole suite (issue 28), and check that
# tests/test_oracles.py and tests/test_limits.py now fail on each. Every file is restored from git
# after its defect, so the files touched must have no uncommitted changes. Run from the repository root:
#     bash scripts/plant_defects.sh            (about half a minute)
set -u
PY=${PYTHON:-.venv/bin/python}
files="sam_cli/limits.py sam_cli/experiments/stickslip.py sam_cli/experiments/sweep_rc.py"
if ! git diff --quiet -- $files; then echo "uncommitted changes in $files: commit them first" >&2; exit 2; fi
failed=0
plant() {  # name, file, text, replacement, tests (-k)
  "$PY" - "$2" "$3" "$4" <<'PY' || exit 2
import sys
path, old, new = sys.argv[1:4]
text = open(path).read()
assert text.count(old) == 1, f"{path}: the text to change is not there once"
open(path, "w").write(text.replace(old, new))
PY
  if "$PY" -m pytest -q -n 0 -x -p no:cacheprovider tests/test_oracles.py tests/test_limits.py -k "$5" >/dev/null 2>&1; then
    echo "NOT CAUGHT: $1"; failed=1
  else
    echo "caught: $1"
  fi
  git checkout -q -- "$2"
}
plant "a different main correction form in sam scaling" sam_cli/limits.py \
  "    return fit.parameters, fit.drop_first, -fit.p" "    return -fit.parameters, fit.drop_first, -fit.p" exact
plant "refined scan points off-centre around alpha_c" sam_cli/experiments/stickslip.py \
  "np.linspace(c - scan.refine_width, c + scan.refine_width, n)" \
  "np.linspace(c - scan.refine_width, c + 0.8 * scan.refine_width, n)" refined
plant "the cutoff fit of P(tau) by tau_min from the wrong tau" sam_cli/experiments/stickslip.py \
  "taus[k] / pst.dt, run_lengths[k], k_min)[:2]" "taus[k] / pst.dt, run_lengths[k], k_min + 1)[:2]" cutoff
plant "every window exponent computed on one window" sam_cli/experiments/stickslip.py \
  "critical_exponent(points, y, y_err, a_c, a_err, side, width))" \
  "critical_exponent(points, y, y_err, a_c, a_err, side, WINDOWS[0]))" window
plant "a decade of the perturbation experiment left empty" sam_cli/experiments/sweep_rc.py \
  "sweep.perturb_max * 0.999999999" "sweep.perturb_max * 0.0999999" decade
plant "the two-state chain's free slope 3 % off" sam_cli/experiments/stickslip.py \
  "return np.where(pi > 0, (1 - free / pi) * dF / dt, -np.inf)[()]" \
  "return np.where(pi > 0, 1.03 * (1 - free / pi) * dF / dt, -np.inf)[()]" free_slope
exit $failed
