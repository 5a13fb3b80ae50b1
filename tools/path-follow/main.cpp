// path-follow: receding-horizon replanning on a live stream of the drone's and the people's
// states.
#include <iostream>
#include <optional>
#include <sstream>

#include "cli/tool.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
#include "io/output.hpp"
#include "plan/follow.hpp"

using namespace saferoute;

int main(int argc, char** argv) {
  cli::use_own_stdin_buffer();
  CLI::App app{
      "Replan a flight as it goes: plan the problem's whole flight first, then read the drone's\n"
      "state and the people's latest head positions and velocities as they arrive (a CSV\n"
      "stream), and every period replan from where the drone is, warm-started from the rest\n"
      "of the previous plan, within a wall-clock budget; a replan that overruns it or ends\n"
      "without a verified path keeps the previous plan. For each input row, writes at once\n"
      "the commanded state one period ahead.",
      "path-follow"};
  std::string problem_file, model_file, input = "-", output = "-", replans;
  plan::FollowOptions options;
  app.add_option("--problem", problem_file,
                 "The problem (JSON, schemas/problem.schema.json): limits, obstacles, goal, the "
                 "people as at the start; its start is the drone's at the first row")
      ->required()
      ->type_name("FILE");
  app.add_option("--model", model_file,
                 "The arousal model (hmm-fit's model.json or vr-simulate's truth-model.json); "
                 "needed when the problem has people and gamma > 0 or a cap")
      ->type_name("FILE");
  app.add_option("states", input,
                 "The stream (CSV): t_s (s), x_m, y_m (z_m in 3-D), vx_mps, vy_mps (vz_mps), "
                 "and per person h = 1, 2, ...: h<h>_x_m, h<h>_y_m, h<h>_z_m, h<h>_vx_mps, "
                 "h<h>_vy_mps, h<h>_vz_mps (without them, the problem's walk); - for stdin")
      ->type_name("FILE")
      ->capture_default_str();
  app.add_option("--period", options.period_s, "Input time between replans in s, 0.001 to 3600")
      ->type_name("S")
      ->check(cli::real(1e-3, 3600.0))
      ->capture_default_str();
  app.add_option("--budget", options.budget_s,
                 "Wall time per replan in s, 1e-6 to 3600: Ipopt stops at it and the previous "
                 "plan stays")
      ->type_name("S")
      ->check(cli::real(1e-6, 3600.0))
      ->capture_default_str();
  app.add_option("--replan-refinements", options.replan_refinements,
                 "Re-solves per replan until the penalty agrees with the dense rule (path-plan's "
                 "refinement), 0 to 100; 0: none (the first solve's quadrature)")
      ->type_name("N")
      ->check(cli::integer(0, 100))
      ->capture_default_str();
  app.add_option("--max-gap-periods", options.max_gap_periods,
                 "A broken stream: a state more than N periods after the last, or farther from "
                 "the plan than the drone flies in N periods at its speed limit, gets a fresh "
                 "plan from that state (a warning says why), and a hold (braking to a stop at "
                 "the acceleration limit) while none can be made; 1 to 1e6")
      ->type_name("N")
      ->check(cli::real(1.0, 1e6))
      ->capture_default_str();
  app.add_option("--recovery-budget", options.recovery_budget_s,
                 "Wall time in s for a fresh plan after a broken stream, 1e-6 to 3600")
      ->type_name("S")
      ->check(cli::real(1e-6, 3600.0))
      ->capture_default_str();
  app.add_option("--replans", replans,
                 "Write each replan as CSV: t_s, adopted, solve_time_ms, iterations, "
                 "remaining_s, outcome (solve times vary with the machine; stdout does not)")
      ->type_name("FILE");
  cli::add_output_option(app, output,
                         "t_s, plan, replanned, the commanded x_m, y_m, z_m, vx_mps, vy_mps, "
                         "vz_mps, ax_mps2, ay_mps2, az_mps2 at t_s + period (CSV); - streams "
                         "each row as its input row is read");
  cli::add_common_options(app,
                          "Example: drone-state-source | path-follow --problem problem.json "
                          "--model hmm.json --replans replans.csv | drone-controller");
  return cli::run_tool(app, argc, argv, [&] {
    cli::check_files({{"states", input}, {"--problem", problem_file}, {"--model", model_file}},
                     {{"-o", output}, {"--replans", replans}});
    const plan::Problem problem = plan::read_problem(problem_file);
    const std::optional<model::ArousalModel> model = plan::read_model_for(problem, model_file);
    io::InputStream in(input);
    plan::Follower follower(problem, model ? &*model : nullptr, options);
    plan::ReplanLog log;
    const auto on_replan = [&](const plan::Replan& r) { log.record(r); };
    std::size_t rows = 0;
    const auto follow = [&](std::ostream& out) {
      rows = plan::follow_stream(in.stream(), io::display_name(input), out, follower, on_replan);
    };
    // To stdout the commands go out as they are made; into a file they are kept and
    // committed with the replans' log at the end (a run stopped early leaves neither).
    std::ostringstream commands;
    if (output == "-")
      follow(std::cout);
    else
      follow(commands);
    io::OutputSet outputs;
    if (output != "-") outputs.add_text(output, std::move(commands).str());
    if (!replans.empty()) outputs.add_text(replans, log.csv());
    outputs.commit();
    io::info("followed " + io::count_of(rows, "state") + ": " +
             io::count_of(log.replans(), "replan") + ", " + std::to_string(log.kept()) +
             " kept the previous plan");
  });
}
