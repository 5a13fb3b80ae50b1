// Library kernels: the per-participant costs behind vr-simulate and feature-extract, and
// eda-preprocess's artefact rules.
#include <benchmark/benchmark.h>

#include <cmath>

#include "eda/artefacts.hpp"
#include "experiment/extract.hpp"
#include "features/features.hpp"
#include "io/csv.hpp"
#include "model/design.hpp"
#include "model/em.hpp"
#include "model/track.hpp"
#include "random/random.hpp"
#include "signal/local_polynomial.hpp"
#include "sim/participant.hpp"
#include "sim/study.hpp"

using namespace saferoute;

namespace {

const sim::SimulationParameters& parameters() {
  static const sim::SimulationParameters p;
  return p;
}

const sim::ParticipantRecording& recording() {
  static const sim::ParticipantRecording r = [] {
    const auto flights = sim::make_flights(parameters());
    return sim::simulate_participant(parameters(), flights, 1, 0, "P01");
  }();
  return r;
}

experiment::SessionInputs session() {
  const sim::ParticipantRecording& r = recording();
  experiment::SessionInputs in;
  in.subject = "P01";
  in.robot.time = {"robot", r.robot_t_s, std::vector<std::size_t>(r.robot_t_s.size(), 0)};
  in.robot.position_m = {r.robot_x_m, r.robot_y_m, r.robot_z_m};
  for (const auto& e : r.events) in.events.push_back({e.flight, e.start_s, e.end_s});
  in.head_position_m = parameters().scene.head_position_m;
  in.phasic.time = {"truth", r.t_s, std::vector<std::size_t>(r.t_s.size(), 0)};
  in.phasic.value = r.driver_true;
  return in;
}

void BM_SimulateParticipant(benchmark::State& state) {
  const auto flights = sim::make_flights(parameters());
  for (auto _ : state) {
    benchmark::DoNotOptimize(sim::simulate_participant(parameters(), flights, 1, 0, "P01"));
  }
}
BENCHMARK(BM_SimulateParticipant)->Unit(benchmark::kMillisecond);

void BM_ParseRobotCsv(benchmark::State& state) {
  const std::string text = sim::robot_csv(recording());
  for (auto _ : state) {
    const io::CsvTable t = io::CsvTable::parse(text, "robot.csv");
    benchmark::DoNotOptimize(t.numbers("x_m"));
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseRobotCsv)->Unit(benchmark::kMillisecond);

void BM_LocalPolynomialFit(benchmark::State& state) {
  // One axis of one participant's robot track at 90 Hz, onto a 10 Hz grid.
  const sim::ParticipantRecording& r = recording();
  std::vector<double> grid;
  for (double t = r.robot_t_s.front(); t <= r.robot_t_s.back(); t += 0.1) grid.push_back(t);
  for (auto _ : state) {
    benchmark::DoNotOptimize(signal::local_polynomial_fit(r.robot_t_s, r.robot_x_m, grid));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * grid.size()));
}
BENCHMARK(BM_LocalPolynomialFit)->Unit(benchmark::kMillisecond);

void BM_ComputeFeatures(benchmark::State& state) {
  features::Vec3<double> p{3.0, 10.0, 1.6}, v{0.0, -5.0, 0.0};
  const features::Vec3<double> head{0.0, 0.0, 1.2};
  for (auto _ : state) {
    p[1] += 1e-9;
    benchmark::DoNotOptimize(features::compute_features<double>(p, v, head));
  }
}
BENCHMARK(BM_ComputeFeatures);

void BM_ExtractSamples(benchmark::State& state) {
  const experiment::SessionInputs in = session();
  for (auto _ : state) benchmark::DoNotOptimize(experiment::extract_samples(in, {}));
}
BENCHMARK(BM_ExtractSamples)->Unit(benchmark::kMillisecond);

// A random dataset of `subjects` x 6,140 samples (10 minutes at 10 Hz each); 56 subjects
// is the paper's size, 343,840 samples.
model::Dataset random_dataset(std::size_t subjects) {
  model::Dataset d;
  Rng rng(3);
  const std::size_t per = 6140, n = subjects * per;
  d.x.resize(Eigen::NoChange, static_cast<Eigen::Index>(n));
  d.y.resize(static_cast<Eigen::Index>(n));
  for (std::size_t s = 0; s < subjects; ++s) {
    d.subjects.push_back(std::string("S").append(std::to_string(s)));
    d.offsets.push_back(s * per);
  }
  d.offsets.push_back(n);
  for (std::size_t i = 0; i < n; ++i) {
    d.t_s.push_back(0.1 * static_cast<double>(i % per));
    for (Eigen::Index f = 0; f < 8; ++f) d.x(f, static_cast<Eigen::Index>(i)) = rng.normal();
    d.y(static_cast<Eigen::Index>(i)) = std::abs(rng.normal());
  }
  return d;
}

const model::Dataset& paper_sized_dataset() {
  static const model::Dataset data = random_dataset(56);
  return data;
}

void BM_NormalEquations(benchmark::State& state) {
  const model::Dataset& d = paper_sized_dataset();
  const model::PolynomialBasis basis(8, 3);
  const model::Design design(d, basis, model::standardisation_of(d), 1);
  const Eigen::VectorXd w = Eigen::VectorXd::Constant(d.y.size(), 0.7);
  Eigen::MatrixXd g;
  Eigen::VectorXd b;
  for (auto _ : state) design.normal_equations(w, g, b);
}
BENCHMARK(BM_NormalEquations)->Unit(benchmark::kMillisecond);

void BM_Predict(benchmark::State& state) {
  const model::Dataset& d = paper_sized_dataset();
  const model::PolynomialBasis basis(8, 3);
  const model::Design design(d, basis, model::standardisation_of(d), 1);
  const Eigen::VectorXd beta =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(basis.size()), 0.01);
  for (auto _ : state) benchmark::DoNotOptimize(design.predict(beta));
}
BENCHMARK(BM_Predict)->Unit(benchmark::kMillisecond);

// arousal-track's work per sample without its CSV: the prediction through the 165-term
// basis and one step of the forward filter, over the paper-sized samples.
void BM_TrackSamples(benchmark::State& state) {
  const model::Dataset& d = paper_sized_dataset();
  model::ArousalModel m;
  m.degree = 3;
  m.standardisation = model::standardisation_of(d);
  m.parameters.beta = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(m.basis().size()), 0.01);
  m.parameters.sigma = 0.5;
  m.parameters.initial = {0.9, 0.1};
  m.parameters.transition = {{{0.98, 0.02}, {0.05, 0.95}}};
  m.parameters.mixture = {{0.6, 0.0, 0.5}, {0.4, 2.0, 1.0}};
  model::SampleStream::Sample s;
  for (auto _ : state) {
    model::Tracker tracker(m);
    for (std::size_t i = 0; i < d.size(); ++i) {
      s.new_subject = i == 0;
      s.y = d.y(static_cast<Eigen::Index>(i));
      for (std::size_t f = 0; f < 8; ++f)
        s.x[f] = d.x(static_cast<Eigen::Index>(f), static_cast<Eigen::Index>(i));
      benchmark::DoNotOptimize(tracker.update(s));
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(d.size()));
}
BENCHMARK(BM_TrackSamples)->Unit(benchmark::kMillisecond);

// Kleckner et al.'s rules and the repair on a 20-minute recording at 1000 Hz (1.2 million
// samples) with an artefact a minute: what --artefacts repair adds to a run.
void BM_FindAndRepairArtefacts(benchmark::State& state) {
  eda::Recording r;
  r.rate_hz = 1000.0;
  for (int i = 0; i < 1200000; ++i) {
    r.t_s.push_back(i / 1000.0);
    r.sc_uS.push_back(5.0 + 0.5 * std::sin(i * 1e-4) + (i % 60000 == 30000 ? 3.0 : 0.0));
  }
  for (auto _ : state) {
    eda::Recording copy = r;
    const std::vector<eda::Artefact> found = eda::find_artefacts(copy);
    eda::repair_artefacts(copy, found);
    benchmark::DoNotOptimize(copy.sc_uS.data());
  }
}
BENCHMARK(BM_FindAndRepairArtefacts)->Unit(benchmark::kMillisecond);

void BM_EmFit(benchmark::State& state) {
  // A fit capped at range(1) EM iterations on range(0) subjects, one thread: the
  // difference of two caps is the cost of the iterations alone (scripts/bench).
  const model::Dataset d = random_dataset(static_cast<std::size_t>(state.range(0)));
  model::FitOptions o;
  o.threads = 1;
  o.max_iterations = static_cast<int>(state.range(1));
  o.tolerance = 1e-300;  // never converge early
  for (auto _ : state) benchmark::DoNotOptimize(model::fit(d, o));
}
BENCHMARK(BM_EmFit)
    ->ArgsProduct({{14, 28, 56}, {1, 6}})
    ->ArgNames({"subjects", "em_iterations"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
