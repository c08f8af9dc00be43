#!/bin/sh
# The live gateway at full bus load, run on a kernel with vcan0 (vcan_tests/vcan_run.sh provides one).
# canplayer plays DIR/load.log onto vcan0 while `navgw run` navigates from it and sends its navigation
# frames on the same bus, twice:
#   1. CPU: navgw's CPU time over the playback from /proc/PID/stat (nothing else reads the bus);
#   2. latency: the same with `candump -L vcan0` recording the bus, then `navgw log latency` on the
#      capture and, as the baseline of the kernel path, `navgw port demo` (send -> kernel receive stamp).
# Each phase prints the rate at which sensor frames actually reached the bus.
#
#   gateway/scripts/vcan_load.sh NAVGW DIR     DIR holds load.log (interface can0); played.log,
#                                              capture.log and navgw_*.log are written there
#
# A load that fills a 1 Mbit/s bus (~7,800 classic 8-byte frames/s) is a simulated drive with a fast IMU:
#   navgw sim urban --imu-rate 3700.0037 --duration 40 --out-log DIR/load.log --truth DIR/truth.csv
# canplayer sleeps before every frame whose time lies ahead, and a sleep costs a User-Mode Linux guest
# more than the 128 us between frames: the played copy has its times floored to 10 ms, so that canplayer
# sleeps once per 10 ms and sends that interval's frames back to back (the same mean rate, bursty).
# NAVGW_LOAD_FLOOR=0 plays the log as recorded (a load that the guest can play frame by frame in real time).
# A third phase generates the load in the kernel instead (gateway/scripts/bcm_load.py: one CAN_BCM cyclic
# task per id of load.log, no user-space sender): the only way a User-Mode Linux guest reaches a saturated
# bus. Its timers fall behind by up to ~15 %, so a load.log of `--imu-rate 4700` (9,750 frames/s set up)
# puts the saturated bus's ~7,800 sensor frames/s and more on vcan0.
set -eu
navgw=$1
dir=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
config=$root/gateway/config/vehicle_sensors.toml
hz=$(getconf CLK_TCK)
if [ "${NAVGW_LOAD_FLOOR:-1}" = 1 ]; then
  awk '{ t = substr($1, 2, length($1) - 2); split(t, a, "."); printf "(%s.%s0000) %s %s\n", a[1], substr(a[2], 1, 2), $2, $3 }' \
    "$dir/load.log" >"$dir/played.log"
else
  cp "$dir/load.log" "$dir/played.log"
fi

# utime + stime of a process in clock ticks (fields 14 and 15 of /proc/PID/stat; the command name,
# field 2, has no blanks here).
cpu_ticks() { awk '{ print $14, $15 }' "/proc/$1/stat"; }
uptime_s() { cut -d ' ' -f 1 /proc/uptime; }

# phase NAME: plays the log with navgw running; CAPTURE=1 also records the bus into capture.log.
phase() {
  name=$1
  if [ "${CAPTURE:-0}" = 1 ]; then
    candump -L vcan0 >"$dir/capture.log" &
    dump=$!
  fi
  "$navgw" run --config "$config" >"$dir/navgw_$name.log" 2>&1 &
  gateway=$!
  sleep 1
  start_cpu=$(cpu_ticks "$gateway")
  start_s=$(uptime_s)
  canplayer -I "$dir/played.log" vcan0=can0
  end_cpu=$(cpu_ticks "$gateway")
  end_s=$(uptime_s)
  frames=$(wc -l <"$dir/played.log")
  echo "$name: $frames sensor frames played in $(echo "$start_s $end_s" | awk '{ printf "%.1f s = %.0f frames/s", $2 - $1, '"$frames"' / ($2 - $1) }')"
  echo "$start_cpu $end_cpu $start_s $end_s $hz" | awk '{
    user = ($3 - $1) / $7; sys = ($4 - $2) / $7; wall = $6 - $5
    printf "  navgw run: user %.2f s + system %.2f s in %.1f s = %.1f %% of one CPU (user %.1f %%, system %.1f %%)\n",
           user, sys, wall, 100 * (user + sys) / wall, 100 * user / wall, 100 * sys / wall
  }'
  kill -TERM "$gateway"
  # A gateway that does not stop within 10 s of SIGTERM is a failure, but the measurements above stand.
  (sleep 10 && kill -KILL "$gateway" 2>/dev/null && echo "  vcan_load: navgw run ignored SIGTERM for 10 s: killed") &
  guard=$!
  status=0
  wait "$gateway" || status=$?
  kill "$guard" 2>/dev/null || true
  [ "$status" = 0 ] || { echo "  vcan_load: navgw run exited with status $status:" >&2; tail -n 5 "$dir/navgw_$name.log" >&2; }
  if [ "${CAPTURE:-0}" = 1 ]; then
    sleep 0.5
    kill "$dump"
    wait "$dump" 2>/dev/null || true
  fi
  tail -n 1 "$dir/navgw_$name.log" | sed 's/^.*\] /  navgw: /'
}

phase cpu
CAPTURE=1 phase latency
"$navgw" log latency --dbc "$root/dbc/nav_output.dbc" --interface vcan0 "$dir/capture.log" | sed 's/^/  /'
"$navgw" port demo --interface vcan0 | sed 's/^/  /'
# Kernel-generated load: navgw's CPU time over the BCM window, and the frames vcan0 carried meanwhile
# (sensor frames plus navgw's own output frames, which its counters line reports).
"$navgw" run --config "$config" >"$dir/navgw_bcm.log" 2>&1 &
gateway=$!
sleep 1
/usr/bin/python3 "$root/gateway/scripts/bcm_load.py" "$dir/load.log" vcan0 30 "$gateway" | sed 's/^bcm_load: /bcm: /'
kill -TERM "$gateway"
wait "$gateway" || echo "  vcan_load: navgw run (bcm phase) exited with status $?" >&2
tail -n 1 "$dir/navgw_bcm.log" | sed 's/^.*\] /  navgw: /'
