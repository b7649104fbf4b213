#!/usr/bin/env bash
# Regenerate the README's example figures from the shipped configs.
#   bash docs/make_figures.sh      (about a minute on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
sam=${SAM:-.venv/bin/sam}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
$sam silo -c configs/silo.toml -o "$tmp/silo.h5" -q --set observables.fields=1
$sam sweep-rc -c configs/sweep_rc.toml -o "$tmp/sweep_rc.h5" -q
$sam stickslip -c configs/stickslip.toml -o "$tmp/stickslip.h5" -q
$sam stickslip -c configs/stickslip_scan.toml -o "$tmp/stickslip_scan.h5" -q
for f in "$tmp"/*.h5; do $sam plot "$f" -o "$tmp/fig" > /dev/null; done
mkdir -p docs/figures
for name in silo_network_0 silo_w_bottom silo_janssen sweep_rc_delta stickslip_F_t stickslip_scan_phase_diagram; do
  cp "$tmp/fig/$name.png" docs/figures/
done
ls -la docs/figures
