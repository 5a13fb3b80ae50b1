// path-plan: the fastest flight from start to goal that keeps predicted arousal under a
// threshold, with speed, acceleration and clearance guaranteed on the continuous curve.
#include <chrono>
#include <optional>

#include "cli/tool.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
#include "io/output.hpp"
#include "plan/output.hpp"

using namespace saferoute;

namespace {
// Of --time-limit, the solver's share; the rest is kept for the verification of the path
// (4,001 samples and exact subdivision per keep-out) and its output.
constexpr double kSolverShare = 0.7;
}  // namespace

int main(int argc, char** argv) {
  const auto started = std::chrono::steady_clock::now();  // --time-limit counts from here
  CLI::App app{
      "Plan a drone trajectory: a Bernstein polynomial of degree N and its duration t_f that\n"
      "minimise J = t_f + gamma * integral of max(0, f_beta(x(t)) - b_a)^2 dt (LGL quadrature)\n"
      "subject to speed, acceleration and clearance limits imposed on control points, so that\n"
      "by the convex-hull property they hold on the whole continuous curve. Solved by Ipopt\n"
      "with exact first and second derivatives; the quadrature is refined until the penalty\n"
      "agrees with a dense adaptive rule to 1%. The result is verified on a dense sampling and\n"
      "exactly by subdivision. Writes the path document (JSON).",
      "path-plan"};
  std::string problem_file, model_file, initial_file, output = "-", samples_out, hulls_out;
  int samples = 0, hulls = -1;
  plan::Overrides overrides;
  plan::SolveOptions options;
  app.add_option("--problem", problem_file, "The problem (JSON, schemas/problem.schema.json), or -")
      ->required()
      ->type_name("FILE");
  app.add_option("--model", model_file,
                 "The arousal model (hmm-fit's model.json, or vr-simulate's truth-model.json: the "
                 "oracle); needed when the problem has humans "
                 "and gamma > 0, else it only adds arousal figures to the output")
      ->type_name("FILE");
  app.add_option("--initial", initial_file,
                 "Start from a previous path document (e.g. the neighbour in a sweep of b_a); "
                 "its degree may be lower (it is elevated)")
      ->type_name("FILE");
  cli::add_output_option(app, output, "The path document (JSON), or - for stdout");
  app.add_option("--samples", samples,
                 "Rows of the dense sampling written to --samples-out (both or neither), 2 to "
                 "10000000")
      ->type_name("N")
      ->check(cli::integer(2, 10000000))
      ->needs(app.add_option("--samples-out", samples_out,
                             "Write t_s, position (m), velocity (m/s), acceleration (m/s^2), "
                             "speed, and per human distance (m) and predicted arousal (CSV); with "
                             "--samples")
                  ->type_name("FILE"));
  app.get_option("--samples-out")->needs("--samples");
  app.add_option("--hulls", hulls,
                 "Levels of de Casteljau subdivision (2^L pieces) for --hulls-out (both or "
                 "neither), 0 to 12")
      ->type_name("L")
      ->check(cli::integer(0, 12))
      ->needs(app.add_option("--hulls-out", hulls_out,
                             "Write the (x, y) convex hull of each piece's control points: "
                             "piece, vertex, x_m, y_m (CSV); with --hulls")
                  ->type_name("FILE"));
  app.get_option("--hulls-out")->needs("--hulls");
  app.add_option("--threshold", overrides.threshold,
                 "Override the problem's b_a (arousal units), -1e6 to 1e6")
      ->type_name("B")
      ->check(cli::within(io::range::target));
  app.add_option("--gamma", overrides.gamma,
                 "Override the problem's penalty coefficient gamma, 0 to 1e12 (1/(arousal^2))")
      ->type_name("G")
      ->check(cli::within(io::range::penalty_weight));
  app.add_option("--max-arousal", overrides.max_arousal,
                 "A hard cap on predicted arousal (the model's units): f_beta <= A at every "
                 "quadrature node and at every local maximum found on 4001 samples; with or "
                 "without the penalty; -1e6 to 1e6. Override of the problem's /penalty/max_arousal")
      ->type_name("A")
      ->check(cli::within(io::range::target));
  app.add_option("--degree", overrides.degree, "Override the polynomial degree N, 3 to 60")
      ->type_name("N")
      ->check(cli::integer(3, 60));
  app.add_option("--nodes", overrides.nodes, "Override the LGL quadrature node count M, 2 to 1000")
      ->type_name("M")
      ->check(cli::integer(2, 1000));
  app.add_option("--starts", options.starts,
                 "Initial guesses: --initial or the problem's own, a smooth curve from start to "
                 "goal, then curves bowed to alternate sides, each within the speed and "
                 "acceleration limits; the least-cost solution wins; 1 to 50")
      ->type_name("K")
      ->check(cli::integer(1, 50))
      ->capture_default_str();
  app.add_option("--continuation-degree", options.continuation_degree,
                 "With humans and a penalty or cap and no --initial: a problem of at least twice "
                 "this degree is solved at this degree first, from every start, then at its own "
                 "from that optimum (never worse than it); 0: every start at the problem's "
                 "degree; 0 to 30")
      ->type_name("N")
      ->check(cli::integer(0, 30))
      ->capture_default_str();
  app.add_option("--max-iterations", options.max_iterations,
                 "Ipopt iterations per start, 1 to 100000")
      ->type_name("N")
      ->check(cli::integer(1, 100000))
      ->capture_default_str();
  cli::add_choice_option<plan::Derivatives>(
      app, "--derivatives",
      "exact, or finite-differences (forward differences as BeBOT uses; for comparison only, "
      "slower and less accurate)",
      {{"exact", plan::Derivatives::exact},
       {"finite-differences", plan::Derivatives::finite_differences}},
      options.derivatives)
      ->type_name("KIND");
  app.add_option("--max-refinements", options.max_refinements,
                 "Re-solves with a refined quadrature (or added arousal-cap nodes) until the "
                 "penalty agrees with the dense rule to 1%; 0 reports the disagreement instead")
      ->type_name("N")
      ->check(cli::integer(0, 100))
      ->capture_default_str();
  app.add_option("--hull-tolerance", options.hull_tolerance,
                 "How tight the speed and acceleration guarantee is: a control point of the "
                 "split velocity or acceleration curve at its limit may exceed the curve by at "
                 "most this fraction of the limit (t_f is then within about as much of the "
                 "optimum); looser pieces are halved, down to 1/32 of the flight, and the "
                 "problem solved again. 1e-4 to 0.5")
      ->type_name("F")
      ->check(cli::within(io::range::hull_tolerance))
      ->capture_default_str();
  cli::add_choice_option<plan::Hessian>(
      app, "--hessian",
      "exact (the Lagrangian's second derivatives), or limited-memory (Ipopt's L-BFGS, for "
      "comparison); finite-differences always uses limited-memory",
      {{"exact", plan::Hessian::exact}, {"limited-memory", plan::Hessian::limited_memory}},
      options.hessian)
      ->type_name("KIND");
  double time_limit_s = 0.0;
  app.add_option("--time-limit", time_limit_s,
                 "Wall-clock limit from path-plan's start (s; 0: none), 0 to 1e6: at 70% of it "
                 "an Ipopt run still going stops at its next iteration, none starts after it, "
                 "and the rest is kept for the verification and the output; the "
                 "best path that converged before is refined no further and written (verified "
                 "as always, with a warning); without one, exit 1 with the status time_limit")
      ->type_name("S")
      ->check(cli::real(0.0, 1e6))
      ->capture_default_str();
  app.add_flag("--verbose", options.verbose,
               "Ipopt's iteration log and each start's result on stderr");
  cli::add_common_options(
      app,
      "Exit status 1: no path: the people's clearances and the obstacles close every way from\n"
      "start to goal (status no_corridor, naming them), Ipopt did not converge, or its result\n"
      "breaks a limit or a clearance (the status and the reason are on stderr; nothing is\n"
      "written). When no start improves on a feasible --initial path, that path is written\n"
      "(status kept_initial_guess, a warning on stderr, exit 0).\n"
      "Example: path-plan --problem problem.json --model hmm.json -o path.json --samples 500 \\\n"
      "           --samples-out path.csv");
  return cli::run_tool(app, argc, argv, [&] {
    cli::check_files(
        {{"--problem", problem_file}, {"--initial", initial_file}, {"--model", model_file}},
        {{"-o", output}, {"--samples-out", samples_out}, {"--hulls-out", hulls_out}});
    plan::Problem problem = plan::read_problem(problem_file);
    plan::apply_overrides(overrides, problem);
    if (!initial_file.empty()) {
      problem.initial_guess =
          plan::guess_from_path(io::read_json(initial_file), io::display_name(initial_file),
                                problem.degree, problem.dimension);
    }
    const std::optional<model::ArousalModel> model = plan::read_model_for(problem, model_file);
    if (time_limit_s > 0.0)
      options.deadline = plan::time_after(started, kSolverShare * time_limit_s);
    const plan::Summary result = plan::solve(problem, model ? &*model : nullptr, options);
    if (result.termination == plan::Termination::no_corridor)
      throw io::Error(io::ExitCode::no_path, result.message);
    // A result that did not converge is not verified: its attempts say why it failed.
    if (!result.usable()) {
      plan::report_failure(result, {});
      throw io::Error(io::ExitCode::no_path, "no path found");
    }
    const plan::Verification check = plan::verify(*result.formulation, result.best.trajectory);
    if (!check.limits_hold) {
      plan::report_failure(result, check);
      throw io::Error(io::ExitCode::no_path, "no path found");
    }
    plan::warn_unsettled(result, options.hull_tolerance);
    const std::string document = io::json_text(plan::path_to_json(options, result, check), output);
    const plan::Formulation& formulation = *result.formulation;
    io::OutputSet outputs;
    if (samples > 0)
      outputs.add_text(samples_out,
                       plan::samples_csv(formulation, result.best.trajectory, samples));
    if (hulls >= 0) outputs.add_text(hulls_out, plan::hulls_csv(result.best.trajectory, hulls));
    outputs.add_text(output, document);
    outputs.commit();
    io::info(result.brief_report());
  });
}
