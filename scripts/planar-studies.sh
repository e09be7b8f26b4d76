#!/usr/bin/env bash
# Re-run the published one-at-a-time studies of the planar pile-up models
# (ref: [PLANAR], docs/references.md): every parameter the tank-car study varied,
# on the 30-car baseline, and the EMU grid speed x lead yaw rate x ballast
# multiplier on two coupled EMU-320 sets. One CSV and one SVG plot per study in
# OUT (default out/planar-studies). About a minute on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/planar-studies}
mkdir -p "$OUT"
cargo build --release --quiet
D=target/release/derail
TANK=scenarios/planar/tank-30.toml
EMU=scenarios/planar/emu320-double.toml

study() { # name scenario --vary ... [--set ...]
    local name=$1 scenario=$2
    shift 2
    "$D" planar --scenario "$scenario" "$@" --vary-out "$OUT/$name" >/dev/null
    echo "$OUT/$name.csv"
}

study consist-length "$TANK" --vary consist.cars=10:100:10
study speed "$TANK" --vary initial.speed_mph=20:60:5
study mu-off "$TANK" --vary friction.mu_off=0.25:1.0:0.25
study mu-on "$TANK" --vary friction.mu_on=0.05:0.3:0.05
study coupler-length "$TANK" --vary coupler.length_ft=2:6:1
study dead-band "$TANK" --vary coupler.dead_band_ft=0:0.5:0.125
study swing-angle "$TANK" --vary coupler.max_swing_deg=10:25:2.5
study stiffness "$TANK" --vary coupler.stiffness_lbf_per_ft=25e6:100e6:25e6
study torque-slope "$TANK" --vary coupler.torque_slope_lbf_ft_per_deg_n=0.65e5:2.6e5:0.65e5
study torque-order "$TANK" --vary coupler.torque_order=6:10:1
for v in 20 30 40; do
    for w in 0.05 0.15 0.25; do
        study "emu-v$v-yaw${w/./p}" "$EMU" --set initial.speed_m_per_s=$v \
            --set initial.lead_yaw_rate_rad_per_s=$w \
            --vary friction.stribeck.ballast_multiplier=1:4:1
    done
done
