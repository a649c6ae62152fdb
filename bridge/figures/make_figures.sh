#!/usr/bin/env bash
# Regenerates bridge/figures/calibration.png (the analogue of the dissertation's Fig. 2.12):
# step responses of the emulated plant, the cubic fits teleop_calibrate makes, per compartment.
# Usage: bridge/figures/make_figures.sh <build-dir>
set -euo pipefail
build=${1:-build}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
emu=$(find "$build" -name teleop_pneumatic_emulator -type f -perm -u+x | head -1)
cal=$(find "$build" -name teleop_calibrate -type f -perm -u+x | head -1)
"$emu" --step-response-csv "$tmp/steps.csv" --segments 3 > /dev/null
"$cal" "$tmp/steps.csv" -o "$tmp/calibration.yaml" > "$tmp/fit.txt"
# coefficients per (segment, compartment) from the tool's table
awk 'NR>1 && $1 ~ /^[0-9]+$/ { gsub(/[\[\],]/, " "); print $1, $2, $6, $7, $8, $9 }' "$tmp/fit.txt" > "$tmp/coef.txt"
awk -F, 'NR>2 { tau = ($2=="a") ? $4 : -$4; print $1, $2, $3, tau }' "$tmp/steps.csv" > "$tmp/points.txt"
{
  echo "set terminal pngcairo size 900,520 font ',10'"
  echo "set output '$here/calibration.png'"
  echo "set termoption noenhanced"
  echo "set title 'Torque -> PWM calibration on the emulated plant (tau = k theta_ss, k = 1 Nm/rad)'"
  echo "set xlabel 'PWM duty u'; set ylabel 'steady torque |tau| [Nm]'; set key left top; set grid"
  plot="plot"
  while read -r seg comp c0 c1 c2 c3; do
    plot="$plot '$tmp/points.txt' using (\$1==$seg && strcol(2) eq '$comp' ? \$3 : 1/0):4 with points pt 7 ps 0.8 title 'segment $seg $comp data',"
    plot="$plot [0:1] $c0 + $c1*x + $c2*x**2 + $c3*x**3 with lines lw 1.5 title 'segment $seg $comp cubic fit',"
  done < "$tmp/coef.txt"
  echo "${plot%,}"
} > "$tmp/plot.gp"
gnuplot "$tmp/plot.gp"
grep -v "^wrote" "$tmp/fit.txt" > "$here/calibration_fit.txt"
rm -rf "$tmp"
echo "wrote $here/calibration.png"
