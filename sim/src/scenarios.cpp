#include "navgw/sim/scenarios.hpp"

#include <array>

#include "navgw/nav/rotation.hpp"

namespace navgw::nav {

namespace {

constexpr double kKmh_mps = 1.0 / 3.6;

// Passenger car: 2.7 m wheelbase, 1.6 m tracks, body roll 4 deg per g of lateral acceleration.
VehicleModel passenger_car() {
  VehicleModel v;
  v.geometry = {2.7, 1.6, 1.6};
  v.roll_per_lateral_accel_rad_per_mps2 = 4.0 * kDegToRad / 9.80665;
  return v;
}

// Segment list builder, so that scenarios read as a route description.
class Route {
 public:
  Route& stop(double duration_s, bool park = false) { return add(StopSegment{duration_s, park}); }
  Route& speed_kmh(double kmh, double accel_mps2) { return add(SpeedSegment{kmh * kKmh_mps, accel_mps2}); }
  Route& straight_m(double distance_m) { return add(StraightSegment{distance_m, 0.0}); }
  Route& turn(TurnDirection d, double radius_m, double angle_deg, double transition_s) {
    return add(TurnSegment{d, radius_m, angle_deg * kDegToRad, transition_s});
  }
  Route& right(double radius_m, double angle_deg, double transition_s) {
    return turn(TurnDirection::kRight, radius_m, angle_deg, transition_s);
  }
  Route& left(double radius_m, double angle_deg, double transition_s) {
    return turn(TurnDirection::kLeft, radius_m, angle_deg, transition_s);
  }
  Route& grade_percent(double percent, double distance_m) {
    return add(GradeSegment{percent / 100.0, distance_m});
  }
  Route& hill_percent(double percent, double length_m, double transition_m) {
    append_hill(segments_, percent / 100.0, length_m, transition_m);
    return *this;
  }
  std::vector<Segment> take() { return std::move(segments_); }

 private:
  Route& add(Segment s) {
    segments_.push_back(s);
    return *this;
  }
  std::vector<Segment> segments_;
};

TrajectorySpec urban() {
  TrajectorySpec spec;
  spec.start.pos = {48.137154 * kDegToRad, 11.576124 * kDegToRad, 567.0};
  spec.start.heading_rad = 90.0 * kDegToRad;
  spec.vehicle = passenger_car();
  Route r;
  r.stop(20.0, true);
  // Block 1: along the street, a red light, right at a junction.
  r.speed_kmh(50, 1.5).straight_m(320).speed_kmh(0, 2.0).stop(18);
  r.speed_kmh(50, 1.8).straight_m(150).speed_kmh(20, 2.0).right(12, 90, 1.0);
  // Block 2: over a hill, left at a junction, a stop sign.
  r.speed_kmh(50, 1.5).straight_m(60).hill_percent(6, 360, 40).straight_m(80);
  r.speed_kmh(25, 2.0).left(18, 90, 1.2).speed_kmh(40, 1.2).straight_m(200).speed_kmh(0, 2.5).stop(4);
  // Block 3: a wide bend, a right turn, traffic.
  r.speed_kmh(50, 1.6).straight_m(120).right(150, 35, 2.0).straight_m(180).speed_kmh(30, 1.5).straight_m(120);
  r.speed_kmh(18, 1.5).right(10, 90, 0.8).speed_kmh(45, 1.5).straight_m(260).speed_kmh(0, 2.2).stop(25);
  // Block 4: a roundabout (right in, left around, right out), then down a grade.
  r.speed_kmh(35, 1.8)
      .straight_m(100)
      .speed_kmh(25, 1.5)
      .right(20, 30, 0.8)
      .left(16, 240, 1.0)
      .right(20, 30, 0.8);
  r.speed_kmh(50, 1.5).grade_percent(-4, 60).straight_m(200).grade_percent(0, 60).straight_m(150);
  // Block 5: stop-and-go traffic, then left onto a main road.
  r.speed_kmh(0, 2.0).stop(20).speed_kmh(30, 1.2).straight_m(80).speed_kmh(0, 1.5).stop(10);
  r.speed_kmh(40, 1.5).straight_m(350).left(25, 90, 1.5).straight_m(250);
  // Block 6: left turn at a light, a slow street, right into a car park.
  r.speed_kmh(0, 2.0).stop(30).speed_kmh(20, 1.5).left(14, 90, 1.0).speed_kmh(30, 1.2).straight_m(300);
  r.speed_kmh(12, 1.5).right(8, 90, 0.8).straight_m(30).speed_kmh(0, 1.5).stop(15, true);
  spec.segments = r.take();
  return spec;
}

TrajectorySpec highway() {
  TrajectorySpec spec;
  spec.start.pos = {48.3538 * kDegToRad, 11.7861 * kDegToRad, 495.0};
  spec.start.heading_rad = 200.0 * kDegToRad;
  spec.vehicle = passenger_car();
  Route r;
  r.stop(15.0, true);
  // On-ramp: a 90 deg curve while accelerating to merge speed.
  r.speed_kmh(60, 2.5).right(120, 90, 3.0).speed_kmh(100, 2.0).speed_kmh(120, 0.8);
  r.straight_m(2500).left(1500, 12, 6.0).straight_m(1500).hill_percent(3, 2400, 300).straight_m(1800);
  r.right(1000, 20, 6.0).straight_m(2200).speed_kmh(100, 1.0).left(800, 25, 6.0).straight_m(1500);
  r.grade_percent(-2.5, 250).straight_m(1200).grade_percent(0, 250).speed_kmh(130, 0.6).straight_m(2500);
  // Exit: decelerate along the off-ramp curve, stop at the junction.
  r.speed_kmh(70, 1.5).right(200, 60, 3.0).speed_kmh(0, 2.0).stop(10, true);
  spec.segments = r.take();
  return spec;
}

TrajectorySpec parking() {
  TrajectorySpec spec;
  spec.start.pos = {52.520008 * kDegToRad, 13.404954 * kDegToRad, 80.0};
  spec.start.heading_rad = 0.0;
  spec.vehicle = passenger_car();
  Route r;
  r.stop(10.0, true);
  r.speed_kmh(10, 1.0).straight_m(25).right(7, 90, 0.6).straight_m(12).speed_kmh(0, 1.5).stop(2);
  // Reverse into a bay on the left: steering right while reversing turns the heading left.
  r.speed_kmh(-5, 0.8).right(5.5, 90, 0.8).straight_m(3).speed_kmh(0, 1.0).stop(8, true);
  // Pull out forward and leave.
  r.speed_kmh(8, 1.0).straight_m(2).left(6, 90, 0.6).straight_m(20).speed_kmh(0, 1.5).stop(5, true);
  spec.segments = r.take();
  return spec;
}

TrajectorySpec figure8() {
  TrajectorySpec spec;
  spec.start.pos = {45.0 * kDegToRad, 7.0 * kDegToRad, 300.0};
  spec.start.heading_rad = 0.0;
  spec.vehicle = passenger_car();
  Route r;
  r.stop(15.0, true);
  r.speed_kmh(15, 1.0);
  for (int lap = 0; lap < 3; ++lap)
    r.right(15, 360, 1.0).left(15, 360, 1.0);
  r.speed_kmh(0, 1.5).stop(10, true);
  spec.segments = r.take();
  return spec;
}

constexpr std::array<std::string_view, 4> kNames{"urban", "highway", "parking", "figure8"};

}  // namespace

std::span<const std::string_view> builtin_scenario_names() noexcept {
  return kNames;
}

std::optional<TrajectorySpec> builtin_scenario(std::string_view name) {
  if (name == "urban") return urban();
  if (name == "highway") return highway();
  if (name == "parking") return parking();
  if (name == "figure8") return figure8();
  return std::nullopt;
}

}  // namespace navgw::nav
