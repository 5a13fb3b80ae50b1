// path-rank: does a model order flight paths as the truth does? A seeded family of
// candidate paths for a problem, scored under the truth and each model, and each model's
// Kendall tau and Spearman rho against the truth for the peak and the excess.
#include "cli/tool.hpp"
#include "io/csv.hpp"
#include "io/log.hpp"
#include "io/output.hpp"
#include "model/model_json.hpp"
#include "plan/ranking.hpp"

using namespace saferoute;

int main(int argc, char** argv) {
  CLI::App app{
      "Rank a family of candidate flight paths under the truth (e.g. vr-simulate's\n"
      "truth-model.json) and under each model, and say how well each model orders them: per\n"
      "model Kendall's tau-b and Spearman's rho against the truth for two measures a planner's\n"
      "cost sees, the peak predicted arousal and the excess (the sum over the people of the\n"
      "integral of max(0, f - L)^2 dt, L the model's own far-field level: its prediction with\n"
      "the robot at the problem's start state). The family: the straight line from start to\n"
      "goal, and paths bent past each person on a drawn side to a drawn distance, at drawn\n"
      "durations and mid-flight slowdowns (a planner's decisions); they keep the start and\n"
      "goal, not the limits or obstacles.",
      "path-rank"};
  std::string problem_file, truth_file, output = "-", family_out;
  std::vector<std::string> model_files;
  plan::FamilyOptions family;
  int threads = 0;
  app.add_option("--problem", problem_file, "The problem (JSON): its start, goal and people")
      ->required()
      ->type_name("FILE");
  app.add_option("--truth", truth_file,
                 "The model the others are judged against (a truth-model.json, or any model)")
      ->required()
      ->type_name("FILE");
  app.add_option("--model", model_files,
                 "A model to judge (hmm-fit's model.json, or another truth); repeat for several; "
                 "named by its file's stem")
      ->required()
      ->allow_extra_args(false)
      ->type_name("FILE");
  app.add_option("--paths", family.paths,
                 "Candidates in the family (the straight line first), 3 to 10000")
      ->type_name("N")
      ->check(CLI::Range(std::size_t{3}, std::size_t{10000}))
      ->capture_default_str();
  app.add_option("--seed", family.seed, "Seed of the family's draws, 0 to 2^63 - 1")
      ->type_name("N")
      ->check(cli::seed())
      ->capture_default_str();
  app.add_option("--max-offset", family.max_offset_m,
                 "The farthest a candidate passes a person, m (from their clearance, at least "
                 "1 m), 1 to 1000")
      ->type_name("M")
      ->check(cli::real(1.0, 1000.0))
      ->capture_default_str();
  app.add_option("--slowest", family.slowest,
                 "Durations are drawn from 1 to this many times the time at the top speed "
                 "(the problem's max_speed_mps, else its start speed, else 5 m/s), 1 to 100")
      ->type_name("F")
      ->check(cli::real(1.0, 100.0))
      ->capture_default_str();
  app.add_option("--family-out", family_out,
                 "Also write the family (CSV): each path's draws, its closest distance, and "
                 "per model its peak and excess")
      ->type_name("FILE");
  cli::add_threads_option(app, threads);
  cli::add_output_option(app, output, "The agreement table (CSV), or - for stdout");
  cli::add_common_options(
      app,
      "Columns: model (the file's stem), truth, paths, kendall_tau_peak, spearman_peak,\n"
      "kendall_tau_excess, spearman_excess (1: the truth's order, 0: none, -1: reversed).\n"
      "Each path is scored on 2001 uniform samples (the excess by the trapezoidal rule).\n"
      "Example: path-rank --problem intersection.json --truth study/truth-model.json \\\n"
      "           --model hmm2.json --model gauss.json --family-out family.csv");
  return cli::run_tool(app, argc, argv, [&] {
    std::vector<io::NamedFile> read = cli::named_files("--model", model_files);
    read.push_back({"--problem", problem_file});
    read.push_back({"--truth", truth_file});
    cli::check_files(read, {{"-o", output}, {"--family-out", family_out}});
    const plan::Problem problem = plan::read_problem(problem_file);
    if (problem.humans.empty())
      io::fail_data("the problem has no people: nothing to rank", {problem_file});
    const model::NamedModel truth{cli::stem_names({truth_file}, "truth").front(),
                                  model::read_model(truth_file)};
    std::vector<model::NamedModel> models;
    const std::vector<std::string> names = cli::stem_names(model_files, "models");
    for (std::size_t m = 0; m < model_files.size(); ++m)
      models.push_back({names[m], model::read_model(model_files[m])});
    const plan::RankingReport report =
        plan::rank_models(problem, plan::candidate_family(problem, family), truth, models, threads);
    io::OutputSet outputs;
    if (!family_out.empty()) outputs.add_text(family_out, plan::family_csv(report));
    outputs.add_text(output, plan::agreement_csv(report));
    outputs.commit();
    for (const plan::RankAgreement& a : report.agreement) {
      io::info(a.model + ": Spearman " + io::format_fixed(a.rho_peak, 3) + " (peak), " +
               io::format_fixed(a.rho_excess, 3) + " (excess) over " +
               io::count_of(report.family.size(), "path"));
    }
  });
}
