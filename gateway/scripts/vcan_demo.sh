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
dbc=$root/dbc/nav_output.dbc
config=$root/gateway/config/vehicle_sensors.toml
cap=$dir/capture.log
duration=$(tail -n 1 "$dir/drive.log" | sed 's/^(\([0-9]*\)\..*/\1/')
duration=$((duration - $(head -n 1 "$dir/drive.log" | sed 's/^(\([0-9]*\)\..*/\1/') + 1))

candump -L vcan0 >"$cap" &
dump=$!
"$navgw" run --config "$config" --duration $((duration + 4)) >"$dir/navgw.log" 2>&1 &
gateway=$!
sleep 1
echo "  playing $duration s of drive onto vcan0; a view of the navigation frames every 10 s:"
canplayer -I "$dir/drive.log" vcan0=can0 &
player=$!

# One line from the latest navigation frames on the bus, decoded with the output DBC.
view() {
  grep -E ' vcan0 60[0-9A-F]#' "$cap" | tail -n 80 |
    "$navgw" dbc decode "$dbc" - --format text --quiet 2>/dev/null |
    awk -v t="$1" '{
        for (i = 1; i < NF; i++) if ($i ~ /^(NAV_MODE|LATITUDE|LONGITUDE|HEADING|SPEED|DISTANCE|NORTH_ACCURACY):$/) {
          x = $(i + 1); gsub(/[,'\''()]/, "", x); v[$i] = x
        }
      }
      END {
        printf "  t+%3d s  mode %-14s lat %-11s lon %-11s heading %5.1f deg  speed %5s m/s  odometer %7s m  1-sigma north %s m\n",
               t, v["NAV_MODE:"], v["LATITUDE:"], v["LONGITUDE:"], v["HEADING:"] * 57.2957795, v["SPEED:"],
               v["DISTANCE:"], v["NORTH_ACCURACY:"]
      }'
}
elapsed=0
while kill -0 "$player" 2>/dev/null; do
  sleep 10
  elapsed=$((elapsed + 10))
  view "$elapsed"
done
wait "$player"
wait "$gateway" || { echo "vcan_demo: navgw run failed:" >&2; cat "$dir/navgw.log" >&2; exit 1; }
sleep 0.5
kill "$dump"
wait "$dump" 2>/dev/null || true
tail -n 3 "$dir/navgw.log" | sed 's/^/  navgw: /'
