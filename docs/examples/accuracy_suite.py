#!/usr/bin/env python3
"""The accuracy suite of docs/accuracy.md ("Matched and mismatched sensor models"), through the gateway path.

Every run is what a user does: `navgw sim` writes a drive as frames of dbc/vehicle_sensors.dbc (candump -L)
with its truth, and `navgw replay` runs it through the shipped gateway/config/vehicle_sensors.toml with only
these changed (issue #12's protocol): [init] from the truth's first row, [navigation] imu_grade, and for the
GNSS case an [inputs.gnss] mapping with stop_after_s = 300. `--score-from` makes the replay score the
final horizontal error over the distance driven after the score start (300 s with GNSS, 0 without), the
largest heading error while moving and the largest position step at rest (summary.json "truth.score").

Cases: seeds 1..N x error profile {matched, mismatched} x IMU grade {consumer, industrial} x
{GNSS 300 s then none, no GNSS with a known start}; one simulated drive (with GNSS frames) serves both
GNSS cases, the second replay's configuration having no [inputs.gnss]. With --independent-drive DIR the
independent generator's drive (its README) is one more case per grade: its CSVs are encoded with
`navgw log encode-csv` into the build directory (never into the repository).

Usage: docs/examples/accuracy_suite.py [--build build/release] [--seeds 20] [--jobs 2] [--scenario urban]
           [--independent-drive testdata/independent_drive] [--out DIR] [--markdown FILE]
Writes DIR (default BUILD/accuracy_suite): one directory per run, results.json, and the markdown table
(stdout, and --markdown FILE).
"""

import argparse
import concurrent.futures
import json
import lzma
import os
import platform
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "gateway" / "config" / "vehicle_sensors.toml"
DBC = ROOT / "dbc" / "vehicle_sensors.dbc"
GNSS_SECONDS = 300.0
GRADES = ("consumer", "industrial")
PROFILES = ("matched", "mismatched")
CASES = ("gnss300", "no_gnss")
CASE_TEXT = {"gnss300": "GNSS 300 s, then none", "no_gnss": "no GNSS, known start"}

GNSS_SECTION = """
[inputs.gnss]
bus = "vehicle"
latitude = "GNSS_POSITION.GNSS_LATITUDE"
longitude = "GNSS_POSITION.GNSS_LONGITUDE"
altitude = "GNSS_ALTITUDE.GNSS_ALTITUDE"
vel_n = "GNSS_VELOCITY.GNSS_VEL_N"
vel_e = "GNSS_VELOCITY.GNSS_VEL_E"
vel_d = "GNSS_VELOCITY.GNSS_VEL_D"
fix = "GNSS_ALTITUDE.GNSS_FIX_TYPE"
min_fix = 3
stop_after_s = {stop}
"""


def first_truth_row(truth_csv):
    """(lat_deg, lon_deg, h_m, yaw_deg) of the first data row of a Groves-layout truth CSV."""
    with open(truth_csv) as f:
        for line in f:
            fields = line.strip().split(",")
            try:
                values = [float(x) for x in fields]
            except ValueError:
                continue  # the header
            return values[1], values[2], values[3], values[9]
    raise SystemExit(f"{truth_csv}: no data row")


def write_config(path, truth_csv, grade, gnss):
    """The shipped configuration with only [init], imu_grade and [inputs.gnss] changed."""
    lat, lon, h, yaw = first_truth_row(truth_csv)
    text = CONFIG.read_text()
    # The DBC paths are relative to the shipped file's directory.
    text = text.replace('dbc = "../../dbc/', f'dbc = "{ROOT}/dbc/')
    init = {"latitude_deg": lat, "longitude_deg": lon, "height_m": h, "heading_deg": yaw}
    for key, value in init.items():
        text, n = re.subn(rf"^{key} = .*$", f"{key} = {value!r}", text, count=1, flags=re.M)
        if n != 1:
            raise SystemExit(f"{CONFIG}: no [init] {key} line to change")
    text, n = re.subn(r"^\[navigation\]$", f'[navigation]\nimu_grade = "{grade}"', text, count=1, flags=re.M)
    if n != 1:
        raise SystemExit(f"{CONFIG}: no [navigation] table")
    if gnss:
        text += GNSS_SECTION.format(stop=GNSS_SECONDS)
    path.write_text(text)


def run(command, log_file):
    with open(log_file, "w") as log:
        result = subprocess.run([str(c) for c in command], stdout=log, stderr=subprocess.STDOUT)
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, command))}: exit {result.returncode}, see {log_file}")


def replay(navgw, directory, log, truth, grade, case):
    """One replay of `log`; returns summary.json's truth.score."""
    directory.mkdir(parents=True, exist_ok=True)
    config = directory / "config.toml"
    write_config(config, truth, grade, gnss=case == "gnss300")
    score_from = GNSS_SECONDS if case == "gnss300" else 0.0
    out = directory / "replay"
    run([navgw, "replay", "--config", config, "--truth", truth, "--score-from", score_from, "--out", out, log],
        directory / "replay.txt")
    summary = json.loads((out / "summary.json").read_text())
    score = summary["truth"]["score"]
    # The comparison ends at the last solution with a valid position: if the 1-sigma passed
    # max_position_sigma_m before the log's end, the final error is that earlier one.
    score["to_the_end"] = score["last_s"] is not None and score["last_s"] >= summary["time"]["last_solution_s"] - 0.5
    return score


def simulated_runs(navgw, out, scenario, grade, profile, seed):
    """Simulates one drive and replays it in both GNSS cases."""
    directory = out / f"{scenario}_{grade}_{profile}_{seed}"
    directory.mkdir(parents=True, exist_ok=True)
    log = directory / "drive.log"
    truth = directory / "truth.csv"
    run([navgw, "sim", scenario, "--grade", grade, "--errors", profile, "--seed", seed, "--gnss", "--out-log", log,
         "--truth", truth], directory / "sim.txt")
    results = []
    for case in CASES:
        score = replay(navgw, directory / case, log, truth, grade, case)
        results.append({"source": scenario, "grade": grade, "profile": profile, "case": case, "seed": seed,
                        "score": score})
    for f in (log, truth):
        f.unlink()  # 40 MB per drive; the scores are in the replay directories
    return results


def encode_independent_drive(navgw, data, out):
    """The independent drive's CSVs as one time-ordered candump log per grade (its README's way)."""
    csv_dir = out / "csv"
    csv_dir.mkdir(parents=True, exist_ok=True)
    # The repository's copy (testdata/independent_drive) has the consumer unit only; the full set both.
    grades = [g for g in GRADES if (data / f"imu_{g}.csv.xz").exists()]
    for name in ("truth", "wheels", "baro", "gnss", *(f"imu_{g}" for g in grades)):
        target = csv_dir / f"{name}.csv"
        if not target.exists():
            with lzma.open(data / f"{name}.csv.xz") as src:
                target.write_bytes(src.read())

    def encode(csv, message, log, *maps, e2e=True):
        command = [navgw, "log", "encode-csv", "--dbc", DBC, "--message", message, "--csv", csv_dir / csv,
                   "--interface", "can0", "--out", out / log]
        for m in maps:
            command += ["--map", m]
        if e2e:
            command.append("--e2e")
        run(command, out / f"{log}.txt")
        return out / log

    common = [
        encode("wheels.csv", "WHEEL_SPEEDS", "wheels.log", "WHEEL_SPEED_FL=fl_mps*3.6", "WHEEL_SPEED_FR=fr_mps*3.6",
               "WHEEL_SPEED_RL=rl_mps*3.6", "WHEEL_SPEED_RR=rr_mps*3.6"),
        encode("baro.csv", "BARO", "baro.log", "BARO_PRESSURE=pressure_pa"),
        encode("gnss.csv", "GNSS_POSITION", "gnss_position.log", "GNSS_LATITUDE=lat_deg", "GNSS_LONGITUDE=lon_deg",
               e2e=False),
        encode("gnss.csv", "GNSS_ALTITUDE", "gnss_altitude.log", "GNSS_ALTITUDE=h_m", "GNSS_FIX_TYPE=3",
               "GNSS_H_ACCURACY=1.5", "GNSS_V_ACCURACY=3"),
        encode("gnss.csv", "GNSS_VELOCITY", "gnss_velocity.log", "GNSS_VEL_N=vn", "GNSS_VEL_E=ve", "GNSS_VEL_D=vd",
               "GNSS_SPEED_ACCURACY=0.1"),
    ]
    logs = {}
    for grade in grades:
        imu = f"imu_{grade}.csv"
        rates = encode(imu, "IMU_RATES", f"imu_rates_{grade}.log", "RATE_X=deg(wx)", "RATE_Y=deg(wy)",
                       "RATE_Z=deg(wz)")
        accel = encode(imu, "IMU_ACCEL", f"imu_accel_{grade}.log", "ACCEL_X=fx", "ACCEL_Y=fy", "ACCEL_Z=fz")
        merged = out / f"drive_{grade}.log"
        run([navgw, "log", "merge", rates, accel, *common, "--out", merged], out / f"merge_{grade}.txt")
        logs[grade] = merged
    return logs, csv_dir / "truth.csv"


def independent_runs(navgw, log, truth, out, grade):
    results = []
    for case in CASES:
        score = replay(navgw, out / f"{grade}_{case}", log, truth, grade, case)
        results.append({"source": "independent", "grade": grade, "profile": "independent", "case": case, "seed": 0,
                        "score": score})
    return results


def table(results, scenario):
    lines = [
        "| source | IMU | errors | case | runs | position valid to the end "
        "| final error / distance after score start: mean | worst "
        "| max heading error while moving: mean | worst | largest position step at rest: mean | worst |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    order = [(scenario, g, p, c) for g in GRADES for p in PROFILES for c in CASES]
    order += [("independent", g, "independent", c) for g in GRADES for c in CASES]
    for source, grade, profile, case in order:
        runs = [r["score"] for r in results
                if (r["source"], r["grade"], r["profile"], r["case"]) == (source, grade, profile, case)]
        if not runs:
            continue
        percent = [s["final_horizontal_percent_of_distance"] for s in runs]
        heading = [s["max_heading_error_moving_deg"] for s in runs]
        step = [s["max_position_step_at_rest_m"] for s in runs]
        distance = statistics.mean(s["distance_m"] for s in runs)
        label = "independent drive" if source == "independent" else f"`navgw sim {source}`"
        lines.append(
            f"| {label} | {grade} | {profile if source != 'independent' else '—'} | {CASE_TEXT[case]} "
            f"({distance:.0f} m) | {len(runs)} | {sum(s['to_the_end'] for s in runs)} "
            f"| {statistics.mean(percent):.3f} % | {max(percent):.3f} % "
            f"| {statistics.mean(heading):.2f}° | {max(heading):.2f}° | {statistics.mean(step):.2f} m "
            f"| {max(step):.2f} m |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build", default="build/release", help="build directory with cli/navgw")
    parser.add_argument("--seeds", type=int, default=20, help="seeds 1..N per case (default 20)")
    parser.add_argument("--jobs", type=int, default=2, help="runs in parallel (default 2)")
    parser.add_argument("--scenario", default="urban", help="built-in scenario (default urban)")
    parser.add_argument("--independent-drive", help="directory of the independent drive's CSVs (its README)")
    parser.add_argument("--out", help="output directory (default BUILD/accuracy_suite)")
    parser.add_argument("--markdown", help="also write the table to this file")
    a = parser.parse_args()
    build = Path(a.build) if Path(a.build).is_absolute() else ROOT / a.build
    navgw = build / "cli" / "navgw"
    if not navgw.exists():
        sys.exit(f"accuracy_suite.py: {navgw} not found: build first")
    out = Path(a.out) if a.out else build / "accuracy_suite"
    out.mkdir(parents=True, exist_ok=True)

    start = time.monotonic()
    cpu_start = os.times()
    results = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        jobs = [pool.submit(simulated_runs, navgw, out, a.scenario, g, p, s)
                for g in GRADES for p in PROFILES for s in range(1, a.seeds + 1)]
        if a.independent_drive:
            logs, truth = encode_independent_drive(navgw, Path(a.independent_drive), out / "independent")
            jobs += [pool.submit(independent_runs, navgw, logs[g], truth, out / "independent", g) for g in logs]
        for job in concurrent.futures.as_completed(jobs):
            results += job.result()
    wall_s = time.monotonic() - start
    cpu = os.times()
    cpu_s = (cpu.children_user - cpu_start.children_user) + (cpu.children_system - cpu_start.children_system)

    (out / "results.json").write_text(json.dumps(results, indent=1))
    text = table(results, a.scenario)
    text += (f"\n{len(results)} replays in {wall_s:.0f} s ({cpu_s:.0f} s of CPU, {a.jobs} jobs) on "
             f"{platform.node()} ({os.cpu_count()} CPUs, {platform.platform()}); "
             f"{time.strftime('%Y-%m-%d')}\n")
    print(text, end="")
    if a.markdown:
        Path(a.markdown).write_text(text)


if __name__ == "__main__":
    main()
