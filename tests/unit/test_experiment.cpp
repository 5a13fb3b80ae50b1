#include <unistd.h>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <random>

#include "experiment/extract.hpp"
#include "experiment/recordings.hpp"
#include "experiment/study.hpp"
#include "formats/xdf.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/output.hpp"
#include "support.hpp"

using namespace saferoute;
using namespace saferoute::experiment;
namespace fs = std::filesystem;

namespace {

fs::path scratch_file(const std::string& name, const std::string& content) {
  const fs::path dir = fs::temp_directory_path() / ("saferoute-exp-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  io::write_text((dir / name).string(), content);
  return dir / name;
}

// A robot track sampled at `rate` from a function of time, with optional noise.
template <typename F>
PositionTrack track(F&& position, double t0, double t1, double rate, double noise_m = 0.0) {
  PositionTrack tr;
  tr.time.source = "robot";
  std::mt19937_64 engine(5);
  std::normal_distribution<double> noise(0.0, noise_m > 0 ? noise_m : 1.0);
  for (long long k = static_cast<long long>(std::ceil(t0 * rate));
       k <= static_cast<long long>(std::floor(t1 * rate)); ++k) {
    const double t = static_cast<double>(k) / rate;
    const auto p = position(t);
    tr.time.t_s.push_back(t);
    tr.time.line.push_back(static_cast<std::size_t>(k) + 2);
    for (int a = 0; a < 3; ++a)
      tr.position_m[a].push_back(p[a] + (noise_m > 0 ? noise(engine) : 0.0));
  }
  return tr;
}

Signal ramp_signal(double t0, double t1, double rate) {
  Signal s;
  s.time.source = "phasic";
  for (double t = t0; t <= t1 + 1e-9; t += 1.0 / rate) {
    s.time.t_s.push_back(t);
    s.time.line.push_back(s.time.t_s.size() + 1);
    s.value.push_back(1.0 + std::sin(t));
  }
  return s;
}

}  // namespace

TEST_CASE("study.json: round trip and checks", "[experiment][study]") {
  StudyInfo s;
  s.head_position_m = {0.5, 0.0, 1.1};
  s.participants = {{"P01", std::nullopt, std::nullopt}, {"P02", Position{1.0, 2.0, 1.3}, 30.0}};
  const StudyInfo back = study_from_json(study_to_json(s), "s");
  CHECK(back.participants.size() == 2);
  CHECK(head_position_of(back, "P01", "s") == Position{0.5, 0.0, 1.1});
  CHECK(head_position_of(back, "P02", "s") == Position{1.0, 2.0, 1.3});
  CHECK(head_yaw_of(back, "P01", "s") == 0.0);  // the scene's
  CHECK(head_yaw_of(back, "P02", "s") == 30.0);
  CHECK(testing::error_message([&] { head_position_of(back, "P09", "s.json"); }) ==
        "s.json: participant 'P09' is not listed in the study");
  io::Json bad = study_to_json(s);
  bad["format_version"] = 2;
  CHECK(testing::error_message([&] { study_from_json(bad, "s.json"); }) ==
        "s.json: unsupported '/format_version' 2 (this is version 1)");
  bad = study_to_json(s);
  bad["scene"]["head_position_m"] = {1.0, 2.0};
  CHECK(testing::error_message([&] { study_from_json(bad, "s.json"); }) ==
        "s.json: '/scene/head_position_m' must be an array of 3 numbers");
  bad = study_to_json(s);
  bad["participants"][0]["id"] = "../x";
  CHECK_THROWS_AS(study_from_json(bad, "s.json"), io::Error);
}

TEST_CASE("time axes reject duplicates, disorder and NaN with their line",
          "[experiment][recordings]") {
  const auto dup = scratch_file("dup.csv", "t_s,x_m,y_m,z_m\n0,0,0,0\n0.1,0,0,0\n0.1,0,0,0\n");
  CHECK(testing::error_message([&] { read_position_track(dup.string()); }) ==
        dup.string() + ":4:1: duplicate time stamp t_s = 0.1 (also on line 3)");
  const auto back = scratch_file("back.csv", "t_s,x_m,y_m,z_m\n0,0,0,0\n0.2,0,0,0\n0.1,0,0,0\n");
  CHECK(testing::error_message([&] { read_position_track(back.string()); }) ==
        back.string() +
            ":4:1: time goes backwards: t_s = 0.1 after 0.2 (rows must be sorted by time)");
  // A frame the tracker lost (NaN) is left out; a track of nothing else is an error.
  const auto nan = scratch_file("nan.csv", "t_s,x_m,y_m,z_m\n0,0,NaN,0\n");
  CHECK(testing::error_message([&] { read_position_track(nan.string()); }) ==
        nan.string() + ":1: no frame with a position (every one is NaN)");
  const auto lost =
      scratch_file("lost.csv", "t_s,x_m,y_m,z_m\n0,1,2,3\n0.1,NaN,NaN,NaN\n0.2,4,5,6\n");
  const PositionTrack kept = read_position_track(lost.string());
  CHECK(kept.time.t_s == std::vector<double>{0.0, 0.2});
  CHECK(kept.position_m[1] == std::vector<double>{2.0, 5.0});
  CHECK(kept.time.line == std::vector<std::size_t>{2, 4});
  const auto missing = scratch_file("missing.csv", "t_s,x_m,z_m\n0,0,0\n");
  CHECK(testing::error_message([&] { read_position_track(missing.string()); }) ==
        missing.string() + ":1: missing column 'y_m' (columns: t_s, x_m, z_m)");
  const auto overlap = scratch_file("ev.csv", "flight,start_s,end_s\na,0,10\nb,5,20\n");
  CHECK(testing::error_message([&] { read_events(overlap.string()); }) ==
        overlap.string() +
            ":3:3: event starts before the previous one ends (events must be sorted and not "
            "overlap)");
}

TEST_CASE("signals without a time column need a rate", "[experiment][recordings]") {
  const auto f = scratch_file("biopac.csv", "EDA,ECG\n1.0,0\n1.1,0\n1.2,0\n");
  CHECK_THROWS_AS(read_signal(f.string(), "EDA"), io::Error);
  const Signal s = read_signal(f.string(), "EDA", 4.0);
  CHECK(s.time.t_s == std::vector<double>{0.0, 0.25, 0.5});
  CHECK(s.value[2] == 1.2);
}

TEST_CASE("gaps are found only inside the window", "[experiment][recordings]") {
  TimeAxis axis{"a", {0.0, 0.1, 0.2, 5.0, 5.1}, {2, 3, 4, 5, 6}};
  CHECK_NOTHROW(check_no_gap(axis, 0.5, 5.0, 5.1));  // the pause before a flight
  CHECK(testing::error_message([&] { check_no_gap(axis, 0.5, 0.0, 5.1); }) ==
        "a:5:1: gap of 4.8 s in the samples (from t_s = 0.2), more than the allowed 0.5 s");
}

TEST_CASE("extraction: a straight fly-by at constant speed", "[experiment][extract]") {
  // The robot flies along y at x = 3 m, 0.4 m above the head, at 5 m/s; it passes the head
  // at t = 30 s. Analytic: d = sqrt(9.16 + (5 (t - 30))^2), ddot = 25 (t - 30) / d.
  const double v = 5.0, t_pass = 30.0;
  const auto position = [&](double t) { return std::array<double, 3>{3.0, v * (t - t_pass), 1.6}; };
  SessionInputs in;
  in.subject = "S1";
  in.robot = track(position, 0.0, 60.0, 90.0, 0.002);  // 2 mm tracker noise
  in.events = {{"fly-by", 0.0, 60.0}};
  in.head_position_m = {0.0, 0.0, 1.2};
  in.phasic = ramp_signal(0.0, 60.0, 32.0);
  const Samples s = extract_samples(in, {});
  REQUIRE(s.t_s.size() == 601);
  // Tolerances: 2 mm noise averaged over the 45-sample window leaves ~0.3 mm in position
  // and sigma sqrt(3 / n) / h = 2.1 mm/s in velocity (see test_signal); the curvature of
  // d(t) near the pass adds a smoothing bias to ddot of at most d''' h^2 / 10 ~ 0.04 m/s.
  // Within h of the track's ends the window is one-sided: the quadratic's slope there has
  // s.d. sigma sqrt(192 / n) / h = 24 mm/s with n = 22 (the inverse 3x3 Hilbert matrix),
  // so those points get 0.1 m/s, about four of those.
  const double h = ExtractOptions{}.smoothing.half_window_s;
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    const double t = s.t_s[i], along = v * (t - t_pass);
    const double d = std::sqrt(9.16 + along * along);
    const bool full_window = t >= h && t <= 60.0 - h;
    const double v_tol = full_window ? 0.015 : 0.1;
    CHECK(s.x[i][features::kD] == Approx(d).margin(full_window ? 2e-3 : 1e-2));
    CHECK(s.x[i][features::kDdot] == Approx(v * along / d).margin(full_window ? 0.05 : 0.1));
    CHECK(s.x[i][features::kY] == Approx(along).margin(full_window ? 2e-3 : 1e-2));
    CHECK(s.x[i][features::kVy] == Approx(v).margin(v_tol));
    CHECK(s.x[i][features::kVx] == Approx(0.0).margin(v_tol));
  }
  // y is normalised to unit standard deviation.
  double mean = 0, ss = 0;
  for (double y : s.y) mean += y / static_cast<double>(s.y.size());
  for (double y : s.y) ss += (y - mean) * (y - mean);
  CHECK(std::sqrt(ss / static_cast<double>(s.y.size())) == Approx(1.0));
  CHECK(s.y_scale > 0.0);
}

TEST_CASE("extraction: a circle around the head at constant speed", "[experiment][extract]") {
  // Radius 6 m at 4 m/s: d is constant, ddot = 0, speed = 4 m/s.
  const double radius = 6.0, speed = 4.0, omega = speed / radius;
  const auto position = [&](double t) {
    return std::array<double, 3>{radius * std::cos(omega * t), radius * std::sin(omega * t), 1.6};
  };
  SessionInputs in;
  in.subject = "S1";
  in.robot = track(position, 0.0, 40.0, 90.0);
  in.events = {{"circle", 0.0, 40.0}};
  in.head_position_m = {0.0, 0.0, 1.2};
  in.phasic = ramp_signal(0.0, 40.0, 32.0);
  const Samples s = extract_samples(in, {});
  // With a full window, quadratic smoothing shrinks the velocity by v omega^2 h^2 / 10
  // (11 mm/s here; +10% for the discrete window, see test_signal) and the position by far
  // less than 1 mm. The one-sided windows at the ends see the cubic term unbalanced: their
  // bias is several times larger.
  const double h = ExtractOptions{}.smoothing.half_window_s;
  const double bias = speed * omega * omega * h * h / 10.0 * 1.1;
  for (std::size_t i = 0; i < s.t_s.size(); ++i) {
    const bool full_window = s.t_s[i] >= h && s.t_s[i] <= 40.0 - h;
    const double tol = full_window ? bias : 5e-2;
    CHECK(s.x[i][features::kD] == Approx(std::sqrt(36.16)).margin(full_window ? 1e-3 : 1e-2));
    CHECK(s.x[i][features::kDdot] == Approx(0.0).margin(tol));
    CHECK(std::hypot(s.x[i][features::kVx], s.x[i][features::kVy]) == Approx(speed).margin(tol));
  }
}

TEST_CASE("extraction: absent robot, baseline, coverage and bad inputs", "[experiment][extract]") {
  const auto position = [](double t) { return std::array<double, 3>{3.0, 5.0 * (t - 30.0), 1.6}; };
  SessionInputs in;
  in.subject = "S1";
  in.robot = track(position, 20.0, 40.0, 90.0);
  in.events = {{"a", 20.0, 40.0}};
  in.phasic = ramp_signal(0.0, 50.0, 32.0);
  ExtractOptions o;
  CHECK(extract_samples(in, o).t_s.size() == 201);  // drop: the flight only
  o.absent = AbsentRobot::park;
  const Samples parked = extract_samples(in, o);
  CHECK(parked.t_s.size() == 501);
  CHECK(parked.t_s.front() == 0.0);
  CHECK(parked.x.front()[features::kX] == Approx(150.0));
  CHECK(parked.x.front()[features::kVx] == 0.0);
  o.keep_baseline = false;
  CHECK(extract_samples(in, o).t_s.front() == Approx(20.0));

  SessionInputs late = in;  // phasic covers only part of the flight
  late.phasic = ramp_signal(30.0, 50.0, 32.0);
  CHECK(extract_samples(late, {}).uncovered == 100);
  SessionInputs apart = in;  // no overlap at all
  apart.phasic = ramp_signal(100.0, 150.0, 32.0);
  CHECK(testing::error_message([&] { extract_samples(apart, {}); }) ==
        "robot: no samples: the robot track, the flight events and the phasic signal (phasic) do "
        "not overlap in time");
  SessionInputs uncovered = in;
  uncovered.events = {{"a", 20.0, 45.0}};
  CHECK(testing::error_message([&] { extract_samples(uncovered, {}); }) ==
        "robot: the robot track does not cover flight 'a' (20 s to 45 s)");
  SessionInputs constant = in;
  std::fill(constant.phasic.value.begin(), constant.phasic.value.end(), 0.5);
  CHECK_THROWS_AS(extract_samples(constant, {}), io::Error);
  o = {};
  o.normalise = Normalisation::none;
  CHECK_NOTHROW(extract_samples(constant, o));
}

TEST_CASE("extraction: a moving head gives relative positions and velocities",
          "[experiment][extract]") {
  const auto robot = [](double) { return std::array<double, 3>{4.0, 0.0, 1.6}; };
  const auto head = [](double t) { return std::array<double, 3>{0.0, 0.1 * t, 1.2}; };
  SessionInputs in;
  in.subject = "S1";
  in.robot = track(robot, 0.0, 10.0, 90.0);
  in.head = track(head, 0.0, 10.0, 60.0);
  in.events = {{"hover", 0.0, 10.0}};
  in.phasic = ramp_signal(0.0, 10.0, 32.0);
  const Samples s = extract_samples(in, {});
  CHECK(s.x[50][features::kY] == Approx(-0.5).margin(1e-9));
  CHECK(s.x[50][features::kVy] == Approx(-0.1).margin(1e-9));
}

TEST_CASE("samples CSV has the documented columns", "[experiment][extract]") {
  Samples s;
  s.subject = "P01";
  s.t_s = {1.5};
  s.x = {{1, 2, 3, 4, 5, 6, 7, 8}};
  s.y = {0.25};
  s.y_scale = 2.0;
  const io::CsvTable t = io::CsvTable::parse(samples_to_csv(s), "s");
  CHECK(t.header() == std::vector<std::string>{"subject", "t_s", "d_m", "ddot_mps", "x_m", "y_m",
                                               "z_m", "vx_mps", "vy_mps", "vz_mps", "bearing_cos",
                                               "speed_mps", "proximity", "approach_near_mps",
                                               "speed_near_mps", "bearing_near", "height_near_m",
                                               "y"});
  CHECK(t.numbers("vz_mps")[0] == 8.0);
}

TEST_CASE("extraction: events that touch give each grid time once", "[experiment][extract]") {
  const auto position = [](double t) { return std::array<double, 3>{3.0, 2.0 * t - 20.0, 1.6}; };
  SessionInputs in;
  in.subject = "S1";
  in.robot = track(position, 0.0, 20.0, 90.0);
  in.events = {{"a", 0.0, 10.0}, {"b", 10.0, 20.0}};
  in.phasic = ramp_signal(0.0, 20.0, 32.0);
  const Samples s = extract_samples(in, {});
  CHECK(s.t_s.size() == 201);
  for (std::size_t i = 1; i < s.t_s.size(); ++i) CHECK(s.t_s[i] > s.t_s[i - 1]);
}

TEST_CASE("An XDF stream is chosen by name or type, else by the guess, never without samples",
          "[experiment][xdf]") {
  using formats::XdfStream;
  const std::vector<XdfStream> streams = {
      {"Markers", "Markers", 0.0, {""}, {1.0}, {}, {}},                 // strings: no values
      {"Empty", "Mocap", 90.0, {"x", "y", "z"}, {}, {{}, {}, {}}, {}},  // no samples
      {"DroneMocap", "Mocap", 0.0, {"x", "y", "z"}, {0.0}, {{1.0}, {2.0}, {3.0}}, {}},
      {"HeadTracker", "Position", 50.0, {"", "", ""}, {0.0}, {{0.0}, {0.0}, {1.6}}, {}}};
  const auto never = [](const XdfStream&) { return false; };
  CHECK(formats::find_stream(streams, "Mocap", never)->name == "DroneMocap");
  CHECK(formats::find_stream(streams, "HeadTracker", never)->name == "HeadTracker");
  CHECK(formats::find_stream(streams, "Markers", never) == nullptr);
  CHECK(formats::find_stream(streams, "", [](const XdfStream& s) {
          return s.type == "Position";
        })->name == "HeadTracker");
  CHECK(formats::describe_streams(streams) ==
        "Markers (Markers), Empty (Mocap), DroneMocap (Mocap), HeadTracker (Position)");
}
