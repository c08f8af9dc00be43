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
# The live view: navgw's own periodic lines (health.log_interval_s, 10 s in this configuration), the
# counters line for the mode and the solution line after it, shown as navgw writes them. Nothing re-reads
# the capture: in a single-CPU guest, grepping a capture that grows by some 1400 lines a second stalls
# canplayer long enough for navgw to time the IMU and wheels out (issue #14). Nor does the view start a
# process while the player plays (forks are slow in a UML guest; the IMU times out after 20 ms): one
# `tail -f`, started before the player, and shell built-ins read two lines per interval.
view() {
  mode=""
  start_s=""
  tail -n +1 -f --pid="$gateway" "$dir/navgw.log" 2>/dev/null | while IFS= read -r line; do
    # [YYYY-MM-DD HH:MM:SS.mmm]: seconds of the day, for "t+" since navgw started.
    case $line in "["[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]" "[0-9][0-9]:[0-9][0-9]:[0-9][0-9]*) ;; *) continue ;; esac
    hms=${line#\[* }
    hms=${hms%%.*}
    h=${hms%%:*}
    m=${hms#*:}
    m=${m%%:*}
    sec=${hms##*:}
    now_s=$((${h#0} * 3600 + ${m#0} * 60 + ${sec#0}))
    [ -n "$start_s" ] || start_s=$now_s
    case $line in
      *"] rx "*" frames "*)
        # The mode is the counters line's last word, its name (dbc/nav_output.dbc NAV_MODE's VAL_ labels).
        mode=${line##* }
        ;;
      *"] solution: "*)
        # lat X deg, lon X deg, heading X deg, speed X m/s, odometer X m, 1-sigma north X m
        set -f
        IFS=' ,'
        # shellcheck disable=SC2086
        set -- ${line#*] solution: }
        unset IFS
        set +f
        printf '  t+%3d s  mode %-14s lat %-11s lon %-11s heading %5s deg  speed %5s m/s  odometer %7s m  1-sigma north %s m\n' \
          $(((now_s - start_s + 86400) % 86400)) "$mode" "$2" "$5" "$8" "${11}" "${14}" "${18}"
        ;;
    esac
  done
}
view &
viewer=$!
sleep 1
echo "  playing $duration s of drive onto vcan0; navgw's view of its solution every 10 s:"
canplayer -I "$dir/drive.log" vcan0=can0 &
player=$!
wait "$player"
wait "$gateway" || { echo "vcan_demo: navgw run failed:" >&2; cat "$dir/navgw.log" >&2; exit 1; }
wait "$viewer" 2>/dev/null || true
sleep 0.5
kill "$dump"
wait "$dump" 2>/dev/null || true
tail -n 3 "$dir/navgw.log" | sed 's/^/  navgw: /'
