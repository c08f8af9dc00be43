#include "ekf_drive.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "navgw/nav/alignment.hpp"
#include "navgw/nav/baro.hpp"
#include "navgw/nav/earth.hpp"
#include "navgw/nav/heading.hpp"
#include "navgw/nav/magnetometer.hpp"
#include "navgw/nav/odometry.hpp"
#include "navgw/nav/rotation.hpp"

namespace navgw::nav::test {
namespace {

constexpr double kRestS = 40.0;
constexpr double kKmh = 1.0 / 3.6;

// The simulator's side of FaultOptions.
void add_faults(SimulatorConfig& sc, const FaultOptions& f) {
  sc.imu.shocks = f.imu_shocks;
  sc.magnetometer.anomalies = f.mag_anomalies;
  if (f.magnetometer) sc.period_ns[stream_index(SimStream::kMagnetometer)] = 40'000'000;
}

SimulatorConfig simulator_config(const DriveOptions& o) {
  SimulatorConfig sc = default_simulator_config(o.grade);
  sc.period_ns[stream_index(SimStream::kEsc)] = 0;
  sc.period_ns[stream_index(SimStream::kSteering)] = 0;
  sc.period_ns[stream_index(SimStream::kGear)] = 0;
  sc.period_ns[stream_index(SimStream::kMagnetometer)] = 0;
  sc.period_ns[stream_index(SimStream::kGnss)] = 100'000'000;
  if (!o.baro) sc.period_ns[stream_index(SimStream::kBaro)] = 0;
  sc.wheels.slip_events = o.slip_events;
  add_faults(sc, o.faults);
  if (o.matched_models) {
    for (InertialTriadErrors* t : {&sc.imu.gyro, &sc.imu.accel}) {
      t->scale_factor_sigma = 0.0;
      t->cross_coupling_sigma = 0.0;
    }
    sc.imu.gyro_g_sensitivity_sigma = 0.0;
    sc.gnss.correlation_time_s = 0.0;
  }
  return sc;
}

// The simulated GNSS position error sampled at the fix rate is AR(1) with this coefficient, exp(-dt / tau)
// (0: white).
double gnss_error_ar1_coefficient(const SimulatorConfig& sc) {
  const double dt_s = static_cast<double>(sc.period_ns[stream_index(SimStream::kGnss)]) * 1e-9;
  return sc.gnss.correlation_time_s > 0.0 ? std::exp(-dt_s / sc.gnss.correlation_time_s) : 0.0;
}

EkfConfig filter_config(const SimulatorConfig& sc, const DriveOptions& o) {
  EkfConfig c;
  c.process = process_noise_from_imu(sc.imu, o.bias_inflation);
  c.initial = initial_sigma_from_imu(sc.imu);
  c.initial.position_m = 1.5;
  c.initial.velocity_mps = 0.05;
  c.initial.odo_scale = 0.03;
  c.initial.mount_rad = 0.01;
  c.initial.baro_bias_m = 3.0;
  const double dt = 1.0 / sc.imu.output_rate_hz;
  if (o.faults.imu_range_known) {
    c.imu_range.gyro_radps = sc.imu.gyro.range;
    c.imu_range.accel_mps2 = sc.imu.accel.range;
  }
  // The baro bias follows the weather: the simulated barometer's random walk and its trend (baro.hpp: ~0.1-1
  // hPa per hour), whose size the filter may know but not its sign or persistence. An unknown trend r
  // drifts the bias by r T over the unaided time T, the variance a random walk of PSD r^2 T also reaches
  // after T; both in metres through the ISA pressure gradient at the start.
  const double p_pa = isa_pressure_pa(test_drive(0.0).start.pos.h_m);
  const double m_per_pa = isa_pressure_altitude_m(p_pa - 0.5) - isa_pressure_altitude_m(p_pa + 0.5);
  const double unaided_s = std::max(kRestS + o.drive_duration_s - o.gnss_off_after_s, 0.0);
  const double rw = sc.baro.weather_random_walk_pa_per_sqrt_s, trend = sc.baro.weather_drift_pa_per_s;
  c.process.baro_bias_rw_m_per_rts = m_per_pa * std::sqrt(rw * rw + trend * trend * unaided_s);
  if (o.matched_models) {
    // Every measurement noise from the simulated sensor itself, so that the NEES tests the filter's models:
    // the odometer speed is the mean of the two rear wheels' white noise; the simulated car has no side
    // slip and no suspension travel, so the constraints are exact (1 mm/s stands for exact: a larger
    // variance on an exact measurement leaves the true error below P, the NEES below the band); the
    // simulated IMU does not vibrate, so the zero-rate update sees the gyro's white noise of one output
    // (Groves (2013) §4.4.3: sigma = ARW / sqrt(dt)); the radii are constant (no scale random walk); the
    // baro noise in metres through the ISA pressure gradient at the start.
    c.noise.odometer_speed_mps = sc.wheels.speed_noise_sigma_mps / std::sqrt(2.0);
    c.noise.odometer_speed_rel = 0.0;
    c.noise.nhc_lateral_mps = c.noise.nhc_vertical_mps = 0.001;
    c.noise.zero_rate_radps = sc.imu.gyro.noise_density / std::sqrt(dt);
    c.process.odo_scale_rw_per_rts = 0.0;
    c.noise.baro_height_m = sc.baro.noise_sigma_pa * m_per_pa;
  } else {
    // Margins as a real installation needs them: the odometer and constraints also carry the per-wheel
    // radius differences and the body roll, the ZARU 1.5 x the white gyro noise for idle vibration.
    c.noise.odometer_speed_mps = 0.05;
    c.noise.nhc_lateral_mps = c.noise.nhc_vertical_mps = 0.02;
    c.noise.zero_rate_radps = 1.5 * sc.imu.gyro.noise_density / std::sqrt(dt);
  }
  return c;
}

double horizontal_error_m(const EkfState& x, const NavState& truth) {
  return curvilinear_ned(x.nav.pos, truth.pos).head<2>().norm();
}

double heading_of(const Mat3& C_b_n) {
  return std::atan2(C_b_n(1, 0), C_b_n(0, 0));
}

EkfState truth_state(const NavState& nav, const VehicleSimulator& sim) {
  EkfState t;
  t.nav = nav;
  t.gyro_bias_radps = sim.imu().gyro_bias_radps();
  t.accel_bias_mps2 = sim.imu().accel_bias_mps2();
  const auto& r = sim.wheels().rolling_radius_m();
  t.odo_scale_error =
      0.5 * (r[wheel_index(WheelPosition::kRearLeft)] + r[wheel_index(WheelPosition::kRearRight)]) /
          sim.wheels().config().nominal_radius_m -
      1.0;
  return t;
}

// What a gateway does with the sensors, around one Ekf.
class Driver {
 public:
  Driver(const DriveOptions& o, const SimulatorConfig& sc, const VehicleGeometry& geometry)
      : options_(o),
        gnss_deweight_(
            std::sqrt(1.0 + 2.0 * sc.gnss.correlation_time_s /
                                (static_cast<double>(sc.period_ns[stream_index(SimStream::kGnss)]) * 1e-9))),
        first_fix_sigma_scale_(std::sqrt(1.0 + gnss_error_ar1_coefficient(sc))),
        ekf_(filter_config(sc, o)),
        detector_(StationaryDetectorConfig{}),
        odometer_([&] {
          OdometryConfig oc;
          oc.geometry = geometry;
          return oc;
        }()),
        mag_reference_(sc.magnetometer.earth),
        mag_calibration_{sc.magnetometer.hard_iron, sc.magnetometer.soft_iron.inverse()} {}

  Ekf& ekf() { return ekf_; }
  const FaultResult& faults() const { return faults_; }

  void on_epoch(const SimEpoch& e) {
    const double t = static_cast<double>(e.t_ns) * 1e-9;  // since the start
    if (e.has(SimStream::kImu)) {
      if (e.imu.saturated) ++faults_.imu_saturated_outputs;
      on_imu(e);
    }
    if (e.has(SimStream::kWheels)) {
      if (in_any(options_.faults.wheel_dropouts, t)) {
        on_wheel_dropout(e);
      } else {
        on_wheels(e);
      }
    }
    if (e.has(SimStream::kGnss)) on_gnss(e);
    if (e.has(SimStream::kBaro)) on_baro(e);
    if (e.has(SimStream::kMagnetometer)) on_magnetometer(e);
  }

 private:
  void on_imu(const SimEpoch& e) {
    const ImuMeasurement& m = e.imu;
    const ImuSample sample{m.t_s, m.omega_ib_b_radps, m.f_ib_b_mps2};
    const StationaryStatus st = detector_.update(sample, max_wheel_mps_);
    const bool at_rest = st.stationary && e.t_s - wheels_moving_at_s_ > 1.0;
    if (!ekf_.initialized()) {
      if (st.stationary && fix_) initialize(e, st);
      return;
    }
    (void)ekf_.predict({m.t_s, m.dt_s, m.omega_ib_b_radps * m.dt_s, m.f_ib_b_mps2 * m.dt_s});
    if (at_rest) {
      (void)ekf_.update_zero_velocity();
      (void)ekf_.update_zero_rate();
    }
  }

  void initialize(const SimEpoch& e, const StationaryStatus& st) {
    const double heading = heading_of(e.truth.nav.C_b_n) + options_.initial_heading_error_rad;
    const CoarseAlignment a =
        coarse_alignment(st.mean_f_ib_b_mps2, heading, 0.035, ekf_.config().initial.accel_bias_mps2,
                         st.std_f_ib_b_mps2.norm() / 10.0);
    EkfInitialState init;
    init.nav.t_s = e.t_s;
    init.nav.pos = fix_->pos;
    init.nav.C_b_n = dcm_from_euler(a.attitude);
    init.sigma_level_rad = a.sigma_level_rad;
    init.sigma_heading_rad = a.sigma_heading_rad;
    init.level_from_specific_force = true;
    init.sigma_height_m = first_fix_sigma_scale_ * fix_->vertical_accuracy_m;
    if (baro_height_m_) {
      init.baro_bias_m = *baro_height_m_ - fix_->pos.h_m;  // the gateway's "reference" calibration
      init.baro_bias_from_height = true;
    }
    ekf_.initialize(init);
  }

  void on_wheels(const SimEpoch& e) {
    OdometryInput in;
    in.t_s = e.t_s;
    in.wheel_speed = e.wheels.speed_mps;
    if (ekf_.initialized()) {
      const Vec3 w_v = ekf_.C_b_v() * ekf_.omega_ib_b_radps();
      in.yaw_rate_radps = w_v.z();
      in.specific_force_x_mps2 = (ekf_.C_b_v() * ekf_.f_ib_b_mps2()).x();
      in.pitch_rad = euler_from_dcm(ekf_.state().nav.C_b_n).pitch_rad;
    }
    const OdometryOutput out = odometer_.update(in);
    max_wheel_mps_ = 0.0;
    for (double s : out.wheel_speed_mps)
      max_wheel_mps_ = std::max(max_wheel_mps_, std::abs(s));
    if (max_wheel_mps_ > 0.0) wheels_moving_at_s_ = e.t_s;
    if (!ekf_.initialized() || !out.usable()) return;
    const bool use_speed = out.trusted() || !options_.trust_odometer_flags;
    (void)ekf_.update_odometer(out.speed_mps, use_speed);
  }

  static bool in_any(const std::vector<TimeWindow>& windows, double t_s) {
    return std::any_of(windows.begin(), windows.end(),
                       [t_s](const TimeWindow& w) { return w.contains(t_s); });
  }

  // Without wheel frames the vehicle may be moving: no ZUPT (it needs the wheels to agree), and the
  // non-holonomic constraints, which hold whenever the wheels roll, alone at the wheel rate.
  void on_wheel_dropout(const SimEpoch& e) {
    wheels_moving_at_s_ = e.t_s;
    if (ekf_.initialized()) (void)ekf_.update_odometer(0.0, false);
  }

  // Tilt-compensated heading (heading.hpp) from the field calibrated with the simulator's exact hard and
  // soft iron, levelled with the filter's roll and pitch; samples with an anomalous field strength or
  // inclination (magnetometer.hpp) are not fused.
  void on_magnetometer(const SimEpoch& e) {
    if (!ekf_.initialized()) return;
    const Vec3 m_b = mag_calibration_.apply(e.magnetometer.field_b);
    const Euler att = euler_from_dcm(ekf_.state().nav.C_b_n);
    const LevelAttitude level{att.roll_rad, att.pitch_rad};
    if (options_.faults.mag_anomaly_check && check_magnetic_anomaly(m_b, level, mag_reference_).anomalous()) {
      ++faults_.mag_anomalies_detected;
      return;
    }
    const double psi_mb = magnetic_heading_rad(m_b, level.roll_rad, level.pitch_rad);
    (void)ekf_.update_mag_heading(true_heading_rad(psi_mb, mag_reference_.declination_rad));
  }

  void on_gnss(const SimEpoch& e) {
    if (!e.gnss.fix) return;
    GnssMeasurement g = e.gnss;
    const double t = static_cast<double>(e.t_ns) * 1e-9;  // since the start
    for (const GnssJump& j : options_.gnss_jumps) {
      if (t >= j.start_s && t < j.start_s + j.duration_s) g.pos = geodetic_from_ned(j.offset_ned_m, g.pos);
    }
    fix_ = g;
    if (!ekf_.initialized() || t >= options_.gnss_off_after_s) return;
    const double k = gnss_deweight_;
    (void)ekf_.update_gnss_position(
        g.pos, k * Vec3(g.horizontal_accuracy_m, g.horizontal_accuracy_m, g.vertical_accuracy_m));
    (void)ekf_.update_gnss_velocity(g.v_eb_n_mps, Vec3::Constant(g.speed_accuracy_mps));
  }

  void on_baro(const SimEpoch& e) {
    baro_height_m_ = isa_pressure_altitude_m(e.baro.pressure_pa);
    const double t = static_cast<double>(e.t_ns) * 1e-9;
    for (const BaroStep& step : options_.faults.baro_steps) {
      if (step.window.contains(t)) *baro_height_m_ += step.height_m;
    }
    if (ekf_.initialized()) (void)ekf_.update_baro(*baro_height_m_);
  }

  DriveOptions options_;
  // The filter treats GNSS position errors as white. For a first-order Gauss-Markov error of correlation
  // time tau sampled every dt (an AR(1) sequence, phi = exp(-dt / tau)) the inverse covariance is
  // tridiagonal, and the best linear unbiased estimate of a constant seen through it weighs the interior
  // samples by (1 - phi) / ((1 + phi) sigma^2) and the two end samples by 1 / ((1 + phi) sigma^2). So each
  // fix carries the information of white noise with sigma sqrt((1 + phi) / (1 - phi)) ~ sqrt(1 + 2 tau / dt)
  // as large (gnss_deweight_), and the fix the filter starts from, the sequence's first, that of sigma
  // sqrt(1 + phi) (first_fix_sigma_scale_: sqrt(2) for tau >> dt, 1 for white errors): the initial height's
  // sigma. Over 4000 simulated GNSS sequences (2 m, 30 s, 10 Hz, 340 s; `nav_ekf_accuracy floor`) the
  // height offset so estimated has 0.776 m rms; starting from the fix's own accuracy, 0.791 m; as one more
  // interior fix, 0.789 m; the exact estimate (which also weighs the last fix), 0.761 m.
  double gnss_deweight_ = 1.0;
  double first_fix_sigma_scale_ = 1.0;
  Ekf ekf_;
  StationaryDetector detector_;
  WheelOdometer odometer_;
  double max_wheel_mps_ = 0.0;
  double wheels_moving_at_s_ = -1e9;
  std::optional<GnssMeasurement> fix_;
  std::optional<double> baro_height_m_;
  MagneticReference mag_reference_;
  MagnetometerCalibration mag_calibration_;
  FaultResult faults_;
};

// Mean error of the baro readings in a window (DriveResult::baro_drift_after_gnss_m).
struct BaroErrorWindow {
  double sum_m = 0.0;
  int count = 0;
  void add(double error_m) {
    sum_m += error_m;
    ++count;
  }
  [[nodiscard]] double mean_m() const { return count > 0 ? sum_m / count : 0.0; }
};

SegmentTrajectory build(const TrajectorySpec& spec) {
  TrajectoryBuildResult r = SegmentTrajectory::build(spec);
  return std::move(*r.trajectory);
}

}  // namespace

TrajectorySpec test_drive(double drive_duration_s) {
  TrajectorySpec spec;
  spec.start.pos = {48.137154 * kDegToRad, 11.576124 * kDegToRad, 567.0};
  spec.start.heading_rad = 60.0 * kDegToRad;
  spec.vehicle.geometry = {2.7, 1.6, 1.6};
  spec.vehicle.roll_per_lateral_accel_rad_per_mps2 = 4.0 * kDegToRad / 9.80665;
  auto& s = spec.segments;
  s.emplace_back(StopSegment{kRestS, true});
  const int blocks = static_cast<int>(std::ceil(drive_duration_s / 130.0));
  for (int b = 0; b < blocks; ++b) {
    s.emplace_back(SpeedSegment{50 * kKmh, 1.5});
    s.emplace_back(StraightSegment{250.0, 0.0});
    s.emplace_back(SpeedSegment{20 * kKmh, 2.0});
    s.emplace_back(TurnSegment{TurnDirection::kRight, 15.0, 90.0 * kDegToRad, 1.0});
    s.emplace_back(SpeedSegment{60 * kKmh, 1.5});
    s.emplace_back(StraightSegment{200.0, 0.0});
    s.emplace_back(TurnSegment{TurnDirection::kLeft, 60.0, 90.0 * kDegToRad, 2.0});
    s.emplace_back(SpeedSegment{0.0, 2.0});
    s.emplace_back(StopSegment{8.0, false});
    s.emplace_back(SpeedSegment{40 * kKmh, 1.5});
    append_hill(s, 0.05, 300.0, 40.0);
    s.emplace_back(SpeedSegment{25 * kKmh, 1.5});
    s.emplace_back(TurnSegment{TurnDirection::kLeft, 20.0, 90.0 * kDegToRad, 1.0});
    s.emplace_back(TurnSegment{TurnDirection::kRight, 20.0, 90.0 * kDegToRad, 1.0});
    s.emplace_back(SpeedSegment{0.0, 2.0});
    s.emplace_back(StopSegment{5.0, false});
  }
  return spec;
}

RestResult run_at_rest(ImuGrade grade, std::uint64_t seed, double rest_s, double heading_error_rad) {
  DriveOptions o;
  o.grade = grade;
  o.seed = seed;
  o.initial_heading_error_rad = heading_error_rad;
  o.gnss_off_after_s = 0.0;  // GNSS only initialises the position
  TrajectorySpec spec = test_drive(0.0);
  std::get<StopSegment>(spec.segments.front()).duration_s = rest_s + 1.0;
  const SegmentTrajectory trajectory = build(spec);
  TrajectorySampler sampler(trajectory);
  SimulatorConfig sc = simulator_config(o);
  sc.max_duration_s = rest_s;
  VehicleSimulator sim(sampler, sc, seed);
  Driver driver(o, sc, spec.vehicle.geometry);
  SimEpoch e;
  RestResult r;
  while (sim.next(e) == SimStatus::kOk) {
    driver.on_epoch(e);
    if (e.has(SimStream::kTruth)) r.truth = truth_state(e.truth.nav, sim);
  }
  const ImuErrorModel& m = sim.imu().switch_on_errors();
  const Mat3 C_n_b = r.truth.nav.C_b_n.transpose();
  const Vec3 f_b = -(C_n_b * gravity_n(r.truth.nav.pos));
  const Vec3 w_b = C_n_b * omega_ie_n(r.truth.nav.pos.lat_rad);
  r.truth.accel_bias_mps2 += m.M_a * f_b;
  r.truth.gyro_bias_radps += m.M_g * w_b + m.G_g_radps_per_mps2 * f_b;
  r.state = driver.ekf().state();
  r.sigma = driver.ekf().sigmas();
  return r;
}

DriveResult run_drive(const DriveOptions& o) {
  const TrajectorySpec spec = test_drive(o.drive_duration_s);
  const SegmentTrajectory trajectory = build(spec);
  TrajectorySampler sampler(trajectory);
  SimulatorConfig sc = simulator_config(o);
  sc.max_duration_s = kRestS + o.drive_duration_s;
  VehicleSimulator sim(sampler, sc, o.seed);
  Driver driver(o, sc, spec.vehicle.geometry);
  DriveResult r;
  r.nees.assign(o.nees_times_s.size(), -1.0);
  SimEpoch e;
  double last_truth_t = 0.0;
  std::size_t next_nees = 0;
  const std::int64_t sample_period_ns = std::llround(o.faults.sample_period_s * 1e9);
  std::vector<DriveSample> samples;
  std::vector<double> gnss_height_errors_m;  // of the fixes fused
  BaroErrorWindow baro_at_gnss_off, baro_at_end;
  const double end_s = kRestS + o.drive_duration_s;
  while (sim.next(e) == SimStatus::kOk) {
    driver.on_epoch(e);
    if (!driver.ekf().initialized()) continue;
    const double t = static_cast<double>(e.t_ns) * 1e-9;
    if (e.has(SimStream::kGnss) && e.gnss.fix && t < o.gnss_off_after_s)
      gnss_height_errors_m.push_back(e.gnss.pos.h_m - e.truth.nav.pos.h_m);
    if (e.has(SimStream::kBaro)) {
      const double baro_error_m = isa_pressure_altitude_m(e.baro.pressure_pa) - e.truth.nav.pos.h_m;
      if (t < o.gnss_off_after_s && t >= o.gnss_off_after_s - 1.0) baro_at_gnss_off.add(baro_error_m);
      if (t >= end_s - 1.0) baro_at_end.add(baro_error_m);
    }
    if (!e.has(SimStream::kTruth)) continue;
    const EkfState& x = driver.ekf().state();
    const double err = horizontal_error_m(x, e.truth.nav);
    if (t >= o.gnss_off_after_s) {
      r.distance_after_gnss_m += std::abs(e.truth.speed_mps) * (t - last_truth_t);
      r.max_horizontal_error_after_gnss_m = std::max(r.max_horizontal_error_after_gnss_m, err);
    } else if (t > kRestS + 30.0) {
      r.max_horizontal_error_with_gnss_m = std::max(r.max_horizontal_error_with_gnss_m, err);
    }
    last_truth_t = t;
    const EkfState truth = truth_state(e.truth.nav, sim);
    const double heading_error = wrap_pi(heading_of(x.nav.C_b_n) - heading_of(truth.nav.C_b_n));
    const double height_error = x.nav.pos.h_m - truth.nav.pos.h_m;
    if (t >= o.gnss_off_after_s) {
      r.max_heading_error_after_gnss_rad =
          std::max(r.max_heading_error_after_gnss_rad, std::abs(heading_error));
      r.max_height_error_after_gnss_m = std::max(r.max_height_error_after_gnss_m, std::abs(height_error));
    }
    if (next_nees < o.nees_times_s.size() && t >= o.nees_times_s[next_nees]) {
      const EkfVector dx = error_between(x, truth);
      const EkfMatrix& P = driver.ekf().covariance();
      r.nees[next_nees++] = nees(dx, P, 0, 9);
      r.nees_error.push_back(dx);
      r.nees_covariance.push_back(P);
      r.nees_speed_mps.push_back(e.truth.speed_mps);
    }
    r.final_horizontal_error_m = err;
    r.final_heading_error_rad = heading_error;
    r.final_height_error_m = height_error;
    r.odo_scale_truth = truth.odo_scale_error;
    if (sample_period_ns > 0 && e.t_ns % sample_period_ns == 0) {
      DriveSample& s = samples.emplace_back(DriveSample{t, x, driver.ekf().sigmas(), driver.ekf().flags(),
                                                        err, r.final_height_error_m,
                                                        r.final_heading_error_rad, e.truth.speed_mps});
      for (std::size_t i = 0; i < kEkfSensorCount; ++i)
        s.health[i] = driver.ekf().health(static_cast<EkfSensor>(i));
    }
    const ImuErrorModel& m = sim.imu().switch_on_errors();
    r.gyro_bias_truth_radps =
        truth.gyro_bias_radps + m.M_g * e.imu.omega_ib_b_radps + m.G_g_radps_per_mps2 * e.imu.f_ib_b_mps2;
  }
  r.gnss_height_offset_floor_m = ar1_constant_estimate(gnss_height_errors_m, gnss_error_ar1_coefficient(sc));
  r.baro_drift_after_gnss_m = baro_at_end.mean_m() - baro_at_gnss_off.mean_m();
  const Ekf& f = driver.ekf();
  r.final_horizontal_sigma_m = f.horizontal_sigma_m();
  r.odo_scale_estimate = f.state().odo_scale_error;
  r.odo_scale_sigma = f.sigmas()(ekf::kOdoScale);
  r.gyro_bias_estimate_radps = f.state().gyro_bias_radps;
  r.gyro_bias_sigma_radps = f.sigmas().segment<3>(ekf::kGyroBias);
  r.flags = f.flags();
  for (std::size_t i = 0; i < kEkfSensorCount; ++i)
    r.health[i] = f.health(static_cast<EkfSensor>(i));
  r.faults = driver.faults();
  r.faults.samples = std::move(samples);
  r.faults.baro_bias_m = f.state().baro_bias_m;
  r.faults.baro_bias_sigma_m = f.sigmas()(ekf::kBaroBias);
  r.faults.clipped_imu_increments = f.clipped_imu_increments();
  return r;
}

double weighted_constant_estimate(const std::vector<double>& y, double w_first, double w_interior,
                                  double w_last) {
  if (y.empty()) return 0.0;
  if (y.size() == 1) return y.front();
  double interior = 0.0;
  for (std::size_t i = 1; i + 1 < y.size(); ++i)
    interior += y[i];
  return (w_first * y.front() + w_interior * interior + w_last * y.back()) /
         (w_first + w_last + w_interior * static_cast<double>(y.size() - 2));
}

double ar1_constant_estimate(const std::vector<double>& y, double phi) {
  const double w_end = 1.0 / (1.0 + phi);
  return weighted_constant_estimate(y, w_end, (1.0 - phi) / (1.0 + phi), w_end);
}

double nees(const EkfVector& dx, const EkfMatrix& P, int first, int count) {
  const Eigen::VectorXd d = dx.segment(first, count);
  return d.dot(P.block(first, first, count, count).ldlt().solve(d));
}

NeesBand nees_band_95(int dims, int runs) noexcept {
  const double k = static_cast<double>(dims) * runs;
  auto quantile = [k](double z) {
    const double c = 2.0 / (9.0 * k);
    return k * std::pow(1.0 - c + z * std::sqrt(c), 3.0);
  };
  return {quantile(-1.959964) / runs, quantile(1.959964) / runs};
}

}  // namespace navgw::nav::test
