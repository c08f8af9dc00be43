#!/bin/sh
# The second RAV4 example: the comma2k19 segment's own CAN log (testdata/comma2k19_rav4/can.log,
# buses can0/can1/can128/can129) plus the logging phone's IMU and GNSS, recorded separately
# (imu.csv, gnss.csv), turned into frames of dbc/vehicle_sensors.dbc on a bus of their own, can2:
#
#   imu.csv  (104 Hz, body forward-right-down, rad/s and m/s^2)
#     -> IMU_RATES  0x170  RATE_X/Y/Z = deg(wx/wy/wz)  deg/s; the phone's axes are already navgw's body
#                          axes (x forward, y right, z down), so there is no remapping
#     -> IMU_ACCEL  0x171  ACCEL_X/Y/Z = fx/fy/fz      m/s^2 specific force (at rest ACCEL_Z ~ -9.8)
#   gnss.csv (u-blox, ~10 Hz: t, lat_deg, lon_deg, speed_mps, utc_ms, alt_m, bearing_deg)
#     -> GNSS_POSITION 0x1E0  latitude, longitude (WGS84, 1e-7 deg); no alive counter or CRC (DBC)
#     -> GNSS_ALTITUDE 0x1E1  GNSS_ALTITUDE = alt_m: ellipsoidal height (it is within 2 m of truth.csv's
#                             ellipsoidal h_m; the geoid is ~32 m below the ellipsoid there, so it is not
#                             height above sea level); fix type 3 (3D)
#     -> GNSS_VELOCITY 0x1E2  the file has speed and course, not NED velocity:
#                               vn = speed cos(bearing), ve = speed sin(bearing)   (bearing: deg from north)
#                               vd = -d(alt_m)/dt, the central difference over the neighbouring fixes
#                             (vd is not zero on this road: truth vd has an RMS of 0.55 m/s; the
#                             difference tracks it with a residual of 0.17 m/s RMS)
#   Accuracy fields, which gnss.csv does not carry, are set from this segment's comparison with truth.csv:
#   horizontal position 1.5 m (RMS difference 1.48 m), vertical 1.2 m (1.14 m), speed 0.2 m/s (0.15 m/s).
#   GNSS_SATELLITES stays 0: the file does not say.
# All frames but GNSS_POSITION get their alive counter and CRC-8 (SAE J1850 with the message's
# NavgwE2EDataId) from `--e2e`. Times are the data set's boot clock, shared by CAN, IMU and GNSS.
#
# Usage: docs/examples/rav4_phone_imu.sh [BUILD_DIR]    (default build/release; needs BUILD_DIR/cli/navgw)
# Writes BUILD_DIR/examples/rav4_phone/: one log per message, phone.log (the five merged) and
# can_phone.log (the car's log and phone.log merged) — generated files, never committed.
set -eu

root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-build/release}
case "$build" in /*) ;; *) build="$root/$build" ;; esac
navgw="$build/cli/navgw"
data=$root/testdata/comma2k19_rav4
dbc="$root/dbc/vehicle_sensors.dbc"
out="$build/examples/rav4_phone"

[ -x "$navgw" ] || { echo "rav4_phone_imu.sh: $navgw not found: build first (./setup.sh build)" >&2; exit 1; }
mkdir -p "$out"

encode() {  # encode CSV MESSAGE OUTPUT [options...]
  csv=$1 message=$2 log=$3
  shift 3
  "$navgw" log encode-csv --dbc "$dbc" --message "$message" --csv "$data/$csv" --interface can2 --out "$out/$log" "$@"
}

encode imu.csv IMU_RATES imu_rates.log --e2e \
  --map 'RATE_X=deg(wx)' --map 'RATE_Y=deg(wy)' --map 'RATE_Z=deg(wz)'
encode imu.csv IMU_ACCEL imu_accel.log --e2e \
  --map 'ACCEL_X=fx' --map 'ACCEL_Y=fy' --map 'ACCEL_Z=fz'
encode gnss.csv GNSS_POSITION gnss_position.log \
  --map 'GNSS_LATITUDE=lat_deg' --map 'GNSS_LONGITUDE=lon_deg'
encode gnss.csv GNSS_ALTITUDE gnss_altitude.log --e2e \
  --map 'GNSS_ALTITUDE=alt_m' --map 'GNSS_FIX_TYPE=3' --map 'GNSS_H_ACCURACY=1.5' --map 'GNSS_V_ACCURACY=1.2'
encode gnss.csv GNSS_VELOCITY gnss_velocity.log --e2e \
  --map 'GNSS_VEL_N=speed_mps*cos(rad(bearing_deg))' --map 'GNSS_VEL_E=speed_mps*sin(rad(bearing_deg))' \
  --map 'GNSS_VEL_D=-ddt(alt_m)' --map 'GNSS_SPEED_ACCURACY=0.2'

"$navgw" log merge "$out/imu_rates.log" "$out/imu_accel.log" "$out/gnss_position.log" \
  "$out/gnss_altitude.log" "$out/gnss_velocity.log" --out "$out/phone.log"
"$navgw" log merge "$data/can.log" "$out/phone.log" --out "$out/can_phone.log"

echo "rav4_phone_imu.sh: $(wc -l < "$out/can_phone.log") frames in $out/can_phone.log" \
  "($(wc -l < "$out/phone.log") of them on can2)"
