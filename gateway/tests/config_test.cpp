#include "navgw/gateway/config.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "navgw/gateway/output.hpp"
#include "navgw/tools/dbc_commands.hpp"

namespace navgw::gw {
namespace {

// A minimal valid configuration; tests replace one line at a time.
std::string base_config() {
  return R"(
[init]
source = "config"
latitude_deg = 45.0
longitude_deg = 7.0
height_m = 250.0
heading_deg = 0.0

[vehicle]
wheelbase_m = 2.7
track_front_m = 1.6
track_rear_m = 1.6

[[bus]]
name = "vehicle"
interface = "vcan0"
dbc = "vehicle_sensors.dbc"

[inputs.wheels]
bus = "vehicle"
unit = "km/h"
rear_left = "WHEEL_SPEEDS.WHEEL_SPEED_RL"
rear_right = "WHEEL_SPEEDS.WHEEL_SPEED_RR"

[inputs.esc]
bus = "vehicle"
yaw_rate = "-ESC_KINEMATICS.YAW_RATE"
yaw_rate_unit = "deg/s"

[output]
bus = "vehicle"
dbc = "nav_output.dbc"
)";
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_config(text, "/cfg/test.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(Config, ParsesAValidFileAndResolvesPathsRelativeToIt) {
  const Config c = parse_config(base_config(), "/cfg/test.toml");
  ASSERT_EQ(c.buses.size(), 1U);
  EXPECT_EQ(c.buses[0].dbc[0], std::filesystem::path("/cfg/vehicle_sensors.dbc"));
  EXPECT_EQ(c.buses[0].log_interface, "vcan0");  // defaults to the live interface
  ASSERT_TRUE(c.wheels);
  EXPECT_FALSE(c.wheels->wheel[0]);
  EXPECT_EQ(c.wheels->wheel[2]->message, "WHEEL_SPEEDS");
  ASSERT_TRUE(c.esc);
  EXPECT_EQ(c.esc->yaw_rate.sign, -1.0);  // the leading '-' flips the axis
  EXPECT_EQ(c.esc->yaw_rate.signal, "YAW_RATE");
  EXPECT_EQ(c.output.dbc, std::filesystem::path("/cfg/nav_output.dbc"));
}

TEST(Config, UnknownKeyIsAnErrorWithItsPositionAndPath) {
  const std::string text =
      replace(base_config(), "yaw_rate_unit = \"deg/s\"", "yaw_rate_unit = \"deg/s\"\nyaw_rte = 1");
  EXPECT_EQ(error_of(text), "/cfg/test.toml:29:1: inputs.esc.yaw_rte: unknown key");
}

TEST(Config, BadEnumValueListsTheChoices) {
  const std::string text = replace(base_config(), "unit = \"km/h\"", "unit = \"kph\"");
  EXPECT_EQ(error_of(text),
            "/cfg/test.toml:21:8: inputs.wheels.unit: expected one of \"km/h\", \"m/s\", \"mph\", \"rpm\", "
            "\"rad/s\", "
            "found \"kph\"");
}

TEST(Config, MissingRequiredKeyNamesTheTable) {
  const std::string text = replace(base_config(), "wheelbase_m = 2.7\n", "");
  EXPECT_NE(error_of(text).find("vehicle: missing required key 'wheelbase_m'"), std::string::npos)
      << error_of(text);
}

TEST(Config, SignalReferenceMustBeMessageDotSignal) {
  const std::string text = replace(base_config(), "\"WHEEL_SPEEDS.WHEEL_SPEED_RL\"", "\"WHEEL_SPEED_RL\"");
  EXPECT_NE(error_of(text).find("inputs.wheels.rear_left: expected \"MESSAGE.SIGNAL\""), std::string::npos);
}

TEST(Config, InputOnAnUndeclaredBusIsAnError) {
  const std::string text =
      replace(base_config(), "[inputs.esc]\nbus = \"vehicle\"", "[inputs.esc]\nbus = \"chassis\"");
  EXPECT_NE(error_of(text).find("inputs.esc.bus: no [[bus]] named \"chassis\""), std::string::npos);
}

TEST(Config, OutOfRangeLatitudeAndWrongTypesAreErrors) {
  EXPECT_EQ(error_of(replace(base_config(), "latitude_deg = 45.0", "latitude_deg = 95.0")),
            "/cfg/test.toml:4:16: init.latitude_deg: must be within (-90, 90)");
  // At the pole the heading is undefined: 90 itself is refused.
  EXPECT_EQ(error_of(replace(base_config(), "latitude_deg = 45.0", "latitude_deg = -90")),
            "/cfg/test.toml:4:16: init.latitude_deg: must be within (-90, 90)");
  EXPECT_NE(error_of(replace(base_config(), "height_m = 250.0", "height_m = \"high\""))
                .find("expected a number, found a string"),
            std::string::npos);
}

TEST(Config, InputLatenciesAreReadAndBoundedToOneSecond) {
  // GIVEN wheel speeds 60 ms and the ESC 15 ms late
  std::string text = replace(base_config(), "unit = \"km/h\"", "unit = \"km/h\"\ndelay_s = 0.06");
  text = replace(text, "yaw_rate_unit = \"deg/s\"", "yaw_rate_unit = \"deg/s\"\ndelay_s = 0.015");
  const Config c = parse_config(text, "/cfg/test.toml");
  EXPECT_EQ(c.wheels->delay_s, 0.06);
  EXPECT_EQ(c.esc->delay_s, 0.015);
  // THEN a latency outside [0, 1] s is refused at its key and position
  const std::string e = error_of(replace(base_config(), "unit = \"km/h\"", "unit = \"km/h\"\ndelay_s = 1.5"));
  EXPECT_NE(e.find("/cfg/test.toml:22:11: inputs.wheels.delay_s: must be within [0, 1] s"), std::string::npos)
      << e;
}

TEST(Config, AutoModeRunsTheFilterWhenItsSensorsAreThere) {
  // GIVEN no navigation.mode: with the ESC yaw rate the filter (the planar one) runs
  EXPECT_EQ(parse_config(base_config(), "/cfg/test.toml").navigation.mode, NavigationMode::kFilter);
  // AND without any rate sensor (heading from differential odometry) dead reckoning does
  std::string text = replace(base_config(),
                             "[inputs.esc]\nbus = \"vehicle\"\nyaw_rate = \"-ESC_KINEMATICS.YAW_RATE\"\n"
                             "yaw_rate_unit = \"deg/s\"\n",
                             "");
  text = replace(text, "[init]", "[navigation]\nmode = \"auto\"\nheading = \"odometry\"\n[init]");
  EXPECT_EQ(parse_config(text, "/cfg/test.toml").navigation.mode, NavigationMode::kDeadReckoning);
  // AND an explicit mode stays
  EXPECT_EQ(parse_config(replace(base_config(), "[init]", "[navigation]\nmode = \"dead_reckoning\"\n[init]"),
                         "/cfg/test.toml")
                .navigation.mode,
            NavigationMode::kDeadReckoning);
}

TEST(Config, HeadingSigmaDefaultsToTwoDegreesAndIsBounded) {
  EXPECT_EQ(parse_config(base_config(), "/cfg/test.toml").init.heading_sigma_deg, 2.0);
  const std::string five =
      replace(base_config(), "heading_deg = 0.0", "heading_deg = 0.0\nheading_sigma_deg = 5");
  EXPECT_EQ(parse_config(five, "/cfg/test.toml").init.heading_sigma_deg, 5.0);
  const std::string e =
      error_of(replace(base_config(), "heading_deg = 0.0", "heading_deg = 0.0\nheading_sigma_deg = 200"));
  EXPECT_NE(e.find("init.heading_sigma_deg: must be within (0, 180]"), std::string::npos) << e;
}

TEST(Config, TheStateFileIsWrittenEveryMinuteUnlessConfiguredOtherwiseWithinADay) {
  EXPECT_EQ(parse_config(base_config(), "/cfg/test.toml").init.state_write_interval_s, 60.0);
  const auto with = [](const std::string& value) {
    return replace(base_config(), "heading_deg = 0.0",
                   "heading_deg = 0.0\nstate_write_interval_s = " + value);
  };
  EXPECT_EQ(parse_config(with("5"), "/cfg/test.toml").init.state_write_interval_s, 5.0);
  for (const char* bad : {"0", "-1", "86401"}) {
    const std::string e = error_of(with(bad));
    EXPECT_NE(e.find("init.state_write_interval_s"), std::string::npos) << bad << ": " << e;
  }
}

TEST(Config, DeadReckoningNeedsWheelsAndAHeadingRateSource) {
  const std::string no_rate = replace(
      base_config(),
      "[inputs.esc]\nbus = \"vehicle\"\nyaw_rate = \"-ESC_KINEMATICS.YAW_RATE\"\nyaw_rate_unit = \"deg/s\"\n",
      "");
  EXPECT_NE(error_of(no_rate).find("heading = \"gyro\" needs [inputs.imu] or [inputs.esc]"),
            std::string::npos);
}

TEST(Config, TomlSyntaxErrorsCarryTheirPosition) {
  const std::string text = replace(base_config(), "wheelbase_m = 2.7", "wheelbase_m = = 2.7");
  const std::string e = error_of(text);
  EXPECT_EQ(e.rfind("/cfg/test.toml:10:15: ", 0), 0U) << e;
}

TEST(Config, OutputMessageOverridesAreValidated) {
  Config c = parse_config(base_config() + "\n[output.messages.NAV_STATUS]\nid = 0x650\nrate_hz = 5\n",
                          "/cfg/test.toml");
  ASSERT_EQ(c.output.messages.count("NAV_STATUS"), 1U);
  EXPECT_EQ(*c.output.messages["NAV_STATUS"].id, 0x650U);
  EXPECT_EQ(*c.output.messages["NAV_STATUS"].rate_hz, 5.0);
  EXPECT_NE(
      error_of(base_config() + "\n[output.messages.NAV_STATUS]\nid = 0x1650\n").find("set extended = true"),
      std::string::npos);
}

TEST(Config, ChoicesBecomeTheEnumsTheNavigatorsAndTheCodecUse) {
  // GIVEN no choices: the defaults (industrial with an IMU, the ESC grade without one)
  const Config d = parse_config(base_config(), "/cfg/test.toml");
  EXPECT_EQ(d.navigation.imu_grade, nav::ImuGrade::kAutomotiveEsc);
  EXPECT_EQ(d.vehicle.speed_wheels, nav::SpeedWheels::kRearAxle);
  EXPECT_EQ(d.vehicle.turn_compensation, nav::TurnCompensation::kLeverArm);
  EXPECT_EQ(d.buses[0].j1939, can::J1939Lookup::kAuto);
  EXPECT_EQ(d.buses[0].e2e_fallback, can::E2eAlgorithmName::kNone);
  // WHEN each is spelled out THEN it maps to its enum value
  std::string text = replace(base_config(), "[init]", "[navigation]\nimu_grade = \"tactical\"\n[init]");
  text = replace(text, "track_rear_m = 1.6",
                 "track_rear_m = 1.6\nspeed_wheels = \"all\"\nturn_compensation = \"axle_average\"");
  text = replace(text, "dbc = \"vehicle_sensors.dbc\"",
                 "dbc = \"vehicle_sensors.dbc\"\nj1939 = \"off\"\ne2e_fallback = \"toyota\"");
  const Config c = parse_config(text, "/cfg/test.toml");
  EXPECT_EQ(c.navigation.imu_grade, nav::ImuGrade::kTactical);
  EXPECT_EQ(c.vehicle.speed_wheels, nav::SpeedWheels::kAllFour);
  EXPECT_EQ(c.vehicle.turn_compensation, nav::TurnCompensation::kAxleAverage);
  EXPECT_EQ(c.buses[0].j1939, can::J1939Lookup::kOff);
  EXPECT_EQ(c.buses[0].e2e_fallback, can::E2eAlgorithmName::kToyota);
  EXPECT_EQ(parse_config(replace(text, "\"all\"", "\"front\""), "/cfg/test.toml").vehicle.speed_wheels,
            nav::SpeedWheels::kFrontAxle);
  EXPECT_EQ(parse_config(replace(text, "\"off\"", "\"all\""), "/cfg/test.toml").buses[0].j1939,
            can::J1939Lookup::kAllExtended);
}

TEST(Config, GradeAndChecksumChoicesAreListedByTheirOwnNames) {
  // The lists come from nav::imu_grade_name and can::to_string: the same words as the simulator and the DBC.
  EXPECT_EQ(error_of(replace(base_config(), "[init]", "[navigation]\nimu_grade = \"mems\"\n[init]")),
            "/cfg/test.toml:3:13: navigation.imu_grade: expected one of \"consumer\", \"industrial\", "
            "\"tactical\", \"navigation\", \"esc\", found \"mems\"");
  EXPECT_EQ(
      error_of(replace(base_config(), "dbc = \"vehicle_sensors.dbc\"",
                       "dbc = \"vehicle_sensors.dbc\"\ne2e_fallback = \"crc16\"")),
      "/cfg/test.toml:18:16: bus[0].e2e_fallback: expected one of \"none\", \"crc8_sae_j1850\", \"crc8h2f\", "
      "\"xor\", \"toyota\", found \"crc16\"");
  EXPECT_EQ(
      error_of(replace(base_config(), "[init]", "[navigation]\nmode = \"kalman\"\n[init]")),
      "/cfg/test.toml:3:8: navigation.mode: expected one of \"auto\", \"dead_reckoning\", \"ins\", found "
      "\"kalman\"");
}

TEST(Config, WatchdogIntervalIsZeroOrPositive) {
  EXPECT_EQ(parse_config(base_config(), "/cfg/test.toml").health.watchdog_interval_s, 0.0);
  EXPECT_EQ(parse_config(base_config() + "\n[health]\nwatchdog_interval_s = 2.5\n", "/cfg/test.toml")
                .health.watchdog_interval_s,
            2.5);
  EXPECT_EQ(error_of(base_config() + "\n[health]\nwatchdog_interval_s = -1\n"),
            "/cfg/test.toml:35:23: health.watchdog_interval_s: must be 0 (half of systemd's WatchdogSec) or "
            "positive");
}

TEST(Config, BusesAreARequiredArrayOfTables) {
  const std::string no_bus =
      replace(base_config(),
              "[[bus]]\nname = \"vehicle\"\ninterface = \"vcan0\"\ndbc = \"vehicle_sensors.dbc\"\n", "");
  EXPECT_EQ(error_of(no_bus).substr(error_of(no_bus).find(": ")),
            ": (top level): missing required [[bus]] array of tables");
  EXPECT_EQ(error_of("bus = []\n"), "/cfg/test.toml:1:7: bus: expected one or more [[bus]] tables");
  EXPECT_EQ(error_of("bus = [1]\n"), "/cfg/test.toml:1:8: bus: expected [[bus]] tables");
}

// Absurd values are refused with their key path (issue #16 item 5).
TEST(ConfigBounds, HeadingAndAnglesWithinOneTurn) {
  EXPECT_EQ(error_of(replace(base_config(), "heading_deg = 0.0", "heading_deg = 400")),
            "/cfg/test.toml:7:15: init.heading_deg: must be within [-360, 360]");
  EXPECT_EQ(error_of(replace(base_config(), "heading_deg = 0.0", "heading_deg = -360")), "");
  EXPECT_EQ(error_of(replace(base_config(), "track_rear_m = 1.6",
                             "track_rear_m = 1.6\nimu_mounting_deg = [0, 0, 720]")),
            "/cfg/test.toml:13:20: vehicle.imu_mounting_deg: each angle must be within [-360, 360]");
}

TEST(ConfigBounds, WheelScalesAndRadiusArePositiveAndPlausible) {
  const auto with = [](const std::string& line) {
    return error_of(replace(base_config(), "track_rear_m = 1.6", "track_rear_m = 1.6\n" + line));
  };
  EXPECT_EQ(with("wheel_scale = [1, 1, 0, 1]"),
            "/cfg/test.toml:13:15: vehicle.wheel_scale: wheel_scale[2] must be within (0, 2], found 0");
  EXPECT_EQ(with("wheel_scale = [1, -1, 1, 1]"),
            "/cfg/test.toml:13:15: vehicle.wheel_scale: wheel_scale[1] must be within (0, 2], found -1");
  EXPECT_EQ(with("wheel_scale = [1.02, 0.98, 1, 1]"), "");
  EXPECT_EQ(with("wheel_radius_m = 0"),
            "/cfg/test.toml:13:18: vehicle.wheel_radius_m: must be positive, found 0");
  EXPECT_EQ(with("wheel_radius_m = -0.3"),
            "/cfg/test.toml:13:18: vehicle.wheel_radius_m: must be positive, found -0.3");
  EXPECT_EQ(with("wheel_radius_m = 30"), "/cfg/test.toml:13:18: vehicle.wheel_radius_m: must be at most 2 m");
}

TEST(ConfigBounds, OneSignalOnTwoWheelsIsAnError) {
  const std::string text = replace(base_config(), "rear_right = \"WHEEL_SPEEDS.WHEEL_SPEED_RR\"",
                                   "rear_right = \"WHEEL_SPEEDS.WHEEL_SPEED_RL\"");
  EXPECT_EQ(error_of(text),
            "/cfg/test.toml:23:14: inputs.wheels.rear_right: WHEEL_SPEEDS.WHEEL_SPEED_RL is already "
            "inputs.wheels.rear_left");
  // The sign does not make it another measurement.
  EXPECT_NE(error_of(replace(text, "rear_right = \"WHEEL", "rear_right = \"-WHEEL")).find("is already"),
            std::string::npos);
}

TEST(ConfigBounds, TimeoutsAndIntervalsWithinADay) {
  const auto with = [](const std::string& line) {
    return error_of(base_config() + "\n[health]\n" + line + "\n");
  };
  EXPECT_EQ(with("log_interval_s = 86401"),
            "/cfg/test.toml:35:18: health.log_interval_s: must be at most a day (86400 s)");
  EXPECT_EQ(with("log_interval_s = 86400"), "");
  EXPECT_EQ(with("watchdog_interval_s = 1e9"),
            "/cfg/test.toml:35:23: health.watchdog_interval_s: must be at most a day (86400 s)");
  EXPECT_EQ(with("timeout_cycles = 1e6"),
            "/cfg/test.toml:35:18: health.timeout_cycles: must be at most 1000 cycles");
  // A count: whole and bounded (1e300 was cast to an integer: undefined behaviour).
  EXPECT_EQ(
      with("invalid_after = 1e300"),
      "/cfg/test.toml:35:17: health.invalid_after: must be a whole number of frames 1..1000, found 1e+300");
  EXPECT_EQ(
      with("invalid_after = 2.5"),
      "/cfg/test.toml:35:17: health.invalid_after: must be a whole number of frames 1..1000, found 2.5");
}

TEST(ConfigBounds, SingularSoftIronMatrixAndDeclinationAreRefused) {
  const std::string mag =
      base_config() +
      "\n[inputs.magnetometer]\nbus = \"vehicle\"\nx = \"MAG.X\"\ny = \"MAG.Y\"\nz = \"MAG.Z\"\n";
  EXPECT_EQ(
      error_of(mag + "soft_iron = [0, 0, 0, 0, 0, 0, 0, 0, 0]\n"),
      "/cfg/test.toml:39:13: inputs.magnetometer.soft_iron: is singular (determinant 0): it would lose the "
      "heading");
  // Rank 2 (the third row the sum of the others), at a scale of 1e-3 (a matrix in other units).
  EXPECT_NE(error_of(mag + "soft_iron = [1e-3, 0, 0, 0, 1e-3, 0, 1e-3, 1e-3, 0]\n").find("is singular"),
            std::string::npos);
  EXPECT_EQ(error_of(mag + "soft_iron = [1e-3, 0, 0, 0, 1e-3, 0, 0, 0, 1e-3]\n"), "");
  EXPECT_EQ(error_of(mag + "declination_deg = 200\n"),
            "/cfg/test.toml:39:19: inputs.magnetometer.declination_deg: must be within [-180, 180]");
}

TEST(ConfigBounds, OutputRateWithinWhatABusCanCarry) {
  const auto with = [](const std::string& rate) {
    return error_of(base_config() + "\n[output.messages.NAV_STATUS]\nrate_hz = " + rate + "\n");
  };
  EXPECT_EQ(with("1e9"),
            "/cfg/test.toml:35:11: output.messages.NAV_STATUS.rate_hz: must be at most 18181 Hz (a 1-byte "
            "frame back "
            "to back on a 1 Mbit/s bus)");
  EXPECT_EQ(with("100"), "");
}

TEST(ConfigBounds, OutputSchedulerRefusesABusLoadAbove100Percent) {
  const std::string dbc = std::string(NAVGW_SOURCE_DIR) + "/dbc/nav_output.dbc";
  OutputConfig oc;
  oc.dbc = dbc;
  // The shipped rates fit a 1 Mbit/s bus.
  EXPECT_NO_THROW(OutputScheduler(oc, load_dbc_or_throw(dbc)));
  // 8-byte classic frames are at least 111 bits: 10 kHz of one is 111 % of 1 Mbit/s.
  oc.messages["NAV_STATUS"].rate_hz = 10000.0;
  try {
    OutputScheduler scheduler(oc, load_dbc_or_throw(dbc));
    ADD_FAILURE() << "10 kHz of NAV_STATUS accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("output.messages.NAV_STATUS.rate_hz: the output messages need ", 0),
              0U)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("of a 1000000 bit/s bus (NAV_STATUS alone"), std::string::npos)
        << e.what();
  }
}

TEST(ConfigBounds, ConfigFileIsBoundedAndADirectoryIsAnError) {
  const std::filesystem::path dir = std::filesystem::path(NAVGW_TEST_OUTPUT_DIR) / "config_bounds";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto load_error = [](const std::filesystem::path& file) {
    try {
      (void)load_config(file);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(load_error(dir), dir.string() + ": is a directory");
  EXPECT_EQ(load_error("/dev/zero"), "/dev/zero: is longer than the limit of 1048576 bytes");
  const std::filesystem::path big = dir / "big.toml";
  std::ofstream(big) << base_config() << "# " << std::string(kMaxTomlFileBytes, 'x') << "\n";
  EXPECT_EQ(load_error(big).rfind(big.string() + ": is ", 0), 0U);
  EXPECT_NE(load_error(big).find("bytes, above the limit of 1048576 bytes"), std::string::npos);
}

TEST(ConfigBounds, DeeplyDottedKeysAreRefusedBeforeTomlppRecurses) {
  // A table header of 100,000 dotted keys overflowed the stack inside toml++.
  std::string header = "[a";
  for (int i = 0; i < 100000; ++i)
    header += ".a";
  EXPECT_EQ(error_of(base_config() + header + "]\n"),
            "/cfg/test.toml:33:2: a dotted key of more than 64 keys (navgw's limit)");
  // The same in a key before '=', and with quoted keys and blanks between them.
  std::string key = "x";
  for (int i = 0; i < 64; ++i)
    key += i % 2 == 0 ? " . \"q.q\"" : ".y";
  EXPECT_EQ(error_of(key + " = 1\n" + base_config()),
            "/cfg/test.toml:1:1: a dotted key of more than 64 keys (navgw's limit)");
  // Dots in strings, comments and numbers are not keys.
  EXPECT_EQ(error_of(base_config() + "# " + std::string(200, '.') + "\n"), "");
  EXPECT_NE(error_of("s = \"" + std::string(200, '.') + "\"\n" + base_config()).find("s: unknown key"),
            std::string::npos);
  EXPECT_NE(
      error_of("s = \"\"\"\n" + std::string(200, '.') + "\"\"\"\n" + base_config()).find("s: unknown key"),
      std::string::npos);
}

// The config fuzzer's corpus (seeds and every input it ever found): each file is a Config or a ConfigError.
TEST(ConfigFuzzCorpus, EveryInputLoadsOrIsAConfigError) {
  std::size_t files = 0;
  std::size_t loaded = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(NAVGW_SOURCE_DIR) /
                                                               "gateway/fuzz/corpus/config")) {
    SCOPED_TRACE(entry.path().string());
    std::string text = read_toml_file(entry.path());
    try {
      (void)parse_config(text, entry.path());
      ++loaded;
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(entry.path().string() + ":", 0), 0U) << e.what();
    }
    ++files;
  }
  EXPECT_GE(files, 10U);  // the seeds committed with the target
  EXPECT_GE(loaded, 2U);  // minimal.toml, vehicle_sensors.toml
}

}  // namespace
}  // namespace navgw::gw
