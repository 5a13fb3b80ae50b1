// path-eval: planned paths scored under arousal models (the learned ones, the simulator's
// truth) on dense rules: duration, distance, arousal integral, peak, time above a level,
// and the paper's cost.
#include "cli/tool.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
#include "io/output.hpp"
#include "model/model_json.hpp"
#include "plan/score.hpp"

using namespace saferoute;

int main(int argc, char** argv) {
  CLI::App app{
      "Score planned paths (path-plan's path documents) under arousal models, the simulator's\n"
      "truth-model.json among them, on dense rules rather than the planner's quadrature nodes:\n"
      "per path and model the duration t_f, the paper's penalty gamma * integral of\n"
      "max(0, f - b_a)^2 dt and cost t_f + penalty, and per person the exact minimum distance,\n"
      "the integral of the predicted arousal f over the flight, its peak, and the time it is\n"
      "above a level. Writes one CSV row per path and model.",
      "path-eval"};
  std::vector<std::string> path_files, model_files, flight_files;
  std::string problem_file, output = "-";
  std::optional<double> threshold, gamma, above;
  int threads = 0;
  app.add_option("paths", path_files, "Path documents (JSON), or - for stdin")->type_name("FILE");
  app.add_option("--flight", flight_files,
                 "A flight as flown (CSV: t_s, x_m, y_m, z_m, vx_mps, vy_mps, vz_mps, e.g. a "
                 "closed loop's realised flight or path-plan's samples CSV), scored on its "
                 "samples (trapezoidal rule); repeat for several; named by its file's stem")
      ->allow_extra_args(false)
      ->type_name("FILE");
  app.add_option("--model", model_files,
                 "An arousal model (hmm-fit's model.json or vr-simulate's truth-model.json); "
                 "repeat for several; named by its file's stem")
      ->required()
      ->allow_extra_args(false)
      ->type_name("FILE");
  app.add_option("--problem", problem_file,
                 "The problem the paths were planned for (JSON): its people, its plane's altitude, "
                 "its b_a and gamma")
      ->required()
      ->type_name("FILE");
  app.add_option("--threshold", threshold,
                 "b_a of the penalty (arousal units), -1e6 to 1e6; default: the problem's")
      ->type_name("B")
      ->check(cli::within(io::range::target));
  app.add_option("--gamma", gamma,
                 "gamma of the penalty, 0 to 1e12 (1/(arousal^2)); default: the problem's")
      ->type_name("G")
      ->check(cli::within(io::range::penalty_weight));
  app.add_option("--above", above,
                 "The level for time_above (arousal units), -1e6 to 1e6; default: b_a")
      ->type_name("A")
      ->check(cli::within(io::range::target));
  double max_gap = plan::ScoreSettings{}.max_gap_s;
  app.add_option("--max-gap", max_gap,
                 "--flight: a step between samples longer than this (s, above 0 and up to 1e6) "
                 "is a hole in the record, with a warning: it is not integrated over and not "
                 "counted in duration_s (the pieces are scored together)")
      ->type_name("S")
      ->check(cli::real(0.0, 1e6, true))
      ->capture_default_str();
  cli::add_threads_option(app, threads);
  cli::add_output_option(app, output, "The table (CSV), or - for stdout");
  cli::add_common_options(
      app,
      "Columns: path, model (the files' stems), duration_s, threshold, gamma, penalty, cost,\n"
      "above, then per person h = 1, 2, ...: min_distance_h<h>_m (from the head), "
      "arousal_integral_h<h>\n"
      "(arousal units x s), arousal_peak_h<h>, time_above_h<h>_s. Integrals by adaptive\n"
      "Gauss-Kronrod to 1e-8 (path-plan's check of its own penalty), the peak and the level's\n"
      "crossings from 4001 samples refined to 1e-12 of t_f.\n"
      "Example: path-eval hmm-1.5.json gauss-1.5.json --model study/truth-model.json \\\n"
      "           --problem problem.json -o scores.csv");
  return cli::run_tool(app, argc, argv, [&] {
    if (path_files.empty() && flight_files.empty())
      io::fail_usage("give path documents, or flights with --flight");
    std::vector<io::NamedFile> read = cli::named_files("path", path_files);
    for (const auto& list :
         {cli::named_files("--flight", flight_files), cli::named_files("--model", model_files)})
      read.insert(read.end(), list.begin(), list.end());
    read.push_back({"--problem", problem_file});
    cli::check_files(read, {{"-o", output}});
    const plan::Problem problem = plan::read_problem(problem_file);
    plan::ScoreSettings settings{threshold.value_or(problem.threshold),
                                 gamma.value_or(problem.gamma), 0.0, max_gap};
    settings.above = above.value_or(settings.threshold);
    std::vector<model::ArousalModel> models;
    for (const std::string& file : model_files) models.push_back(model::read_model(file));
    std::vector<plan::NamedScoringModel> named_models;
    const std::vector<std::string> model_names = cli::stem_names(model_files, "models");
    for (std::size_t m = 0; m < models.size(); ++m)
      named_models.push_back({model_names[m], &models[m]});
    std::vector<plan::NamedPath> paths;
    const std::vector<std::string> path_names = cli::stem_names(path_files, "paths");
    for (std::size_t p = 0; p < path_files.size(); ++p) {
      const plan::InitialGuess g = plan::path_trajectory(
          io::read_json(path_files[p]), io::display_name(path_files[p]), problem.dimension);
      plan::NamedPath& path = paths.emplace_back();
      path.name = path_names[p];
      path.trajectory = {g.control_points, g.duration_s};
    }
    const std::vector<std::string> flight_names = cli::stem_names(flight_files, "flights");
    for (std::size_t f = 0; f < flight_files.size(); ++f) {
      // Filled in place: a temporary NamedPath's empty trajectory moved into the vector gave
      // GCC 12 a -Wmaybe-uninitialized false positive inside Eigen's storage.
      plan::NamedPath& flight = paths.emplace_back();
      flight.name = flight_names[f];
      flight.flight = plan::read_flight(flight_files[f]);
      if (const plan::FlightGaps gaps = plan::flight_gaps(flight.flight, max_gap); gaps.count > 0) {
        io::warn(io::display_name(flight_files[f]) + ": " + io::count_of(gaps.count, "step") +
                 " longer than --max-gap " + io::format_general(max_gap, 6) + " s (the longest " +
                 io::format_general(gaps.longest_s, 6) +
                 " s): holes in the record, not integrated over; scored as its " +
                 std::to_string(gaps.count + 1) + " flown pieces");
      }
    }
    io::write_text(output, plan::scores_csv(problem, paths, named_models, settings, threads));
    io::info("scored " + io::count_of(paths.size(), "path") + " under " +
             io::count_of(models.size(), "model"));
  });
}
