#!/bin/sh
# The live half of `./setup.sh demo`, run on a kernel with vcan0 (vcan_tests/vcan_run.sh provides one):
# navgw run navigates from vcan0 while canplayer plays a recorded drive onto it in real time and candump
# records the whole bus (the played sensor frames and the gateway's navigation frames).
#
#   gateway/scripts/vcan_demo.sh NAVGW DIR     DIR holds drive.log; capture.log and navgw.log are written
set -eu
navgw=$1
dir=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
config=$root/gateway/config/vehicle_sensors.toml
cap=$dir/capture.log
duration=$(tail -n 1 "$dir/drive.log" | sed 's/^(\([0-9]*\)\..*/\1/')
duration=$((duration - $(head -n 1 "$dir/drive.log" | sed 's/^(\([0-9]*\)\..*/\1/') + 1))

candump -L vcan0 >"$cap" &
dump=$!
"$navgw" run --config "$config" --duration $((duration + 4)) >"$dir/navgw.log" 2>&1 &
gateway=$!
sleep 1
echo "  playing $duration s of drive onto vcan0; navgw's view of its solution every 10 s:"
canplayer -I "$dir/drive.log" vcan0=can0 &
player=$!

# The live view: navgw's own periodic lines (health.log_interval_s, 10 s in this configuration), the
# counters line for the mode and the solution line after it, shown as they appear in navgw.log. Nothing
# re-reads the capture: in a single-CPU guest, grepping a capture that grows by some 1400 lines a second
# stalls canplayer long enough for navgw to time the IMU and wheels out (issue #14). navgw.log grows by
# two lines per interval, so each look at it is constant work.
view() {
  tail -n 12 "$dir/navgw.log" | awk -v t="$1" '
    / rx [0-9]+ frames / { mode = $NF }
    /\] solution: / { s = $0; sub(/.*\] solution: /, "", s); n = split(s, f, /[ ,]+/) }
    END {
      # The mode is the counters line'\''s last word, a number (dbc/nav_output.dbc NAV_MODE) or its name.
      split("initialising aligning navigating dead_reckoning invalid", names, " ")
      if (mode ~ /^[0-9]+$/ && (mode + 1) in names) mode = names[mode + 1]
      for (i = 1; i < n; i++) v[f[i]] = f[i + 1]
      printf "  t+%3d s  mode %-14s lat %-11s lon %-11s heading %5s deg  speed %5s m/s  odometer %7s m  1-sigma north %s m\n",
             t, mode, v["lat"], v["lon"], v["heading"], v["speed"], v["odometer"], v["north"]
    }'
}
start_s=$(date +%s)
shown=0
while kill -0 "$player" 2>/dev/null; do
  sleep 1
  lines=$(grep -c '] solution: ' "$dir/navgw.log" || true)
  if [ "$lines" -gt "$shown" ]; then
    shown=$lines
    view $(($(date +%s) - start_s))
  fi
done
wait "$player"
wait "$gateway" || { echo "vcan_demo: navgw run failed:" >&2; cat "$dir/navgw.log" >&2; exit 1; }
sleep 0.5
kill "$dump"
wait "$dump" 2>/dev/null || true
tail -n 3 "$dir/navgw.log" | sed 's/^/  navgw: /'
