// arousal-eval: fitted models on (held-out) subjects: log-likelihood, fit, and the
// likelihood-ratio test against the first model.
#include "cli/tool.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
#include "io/output.hpp"
#include "model/dataset.hpp"
#include "model/evaluate.hpp"
#include "model/model_json.hpp"

using namespace saferoute;

int main(int argc, char** argv) {
  CLI::App app{
      "Evaluate fitted arousal models on samples, typically of held-out subjects: the total and\n"
      "per-sample log-likelihood (forward algorithm for the HMM, Gaussian density for the\n"
      "baseline), MSE and R^2 of f_beta against y (all samples, and those an HMM decodes as\n"
      "attentive), and lambda = 2 (LL - LL_first) with its chi-square p-value against the first\n"
      "model. Writes one CSV row per model.",
      "arousal-eval"};
  std::vector<std::string> model_files, inputs;
  std::string output = "-", predictions, subjects;
  int threads = 0;
  app.add_option("--model", model_files,
                 "A model.json (repeat for several; the first is the reference of the test); named "
                 "by its file's stem")
      ->required()
      ->allow_extra_args(false)
      ->type_name("FILE");
  app.add_option("samples", inputs, "Samples CSV files, or - for stdin")
      ->required()
      ->type_name("FILE");
  app.add_option("--subjects", subjects,
                 "Evaluate only the subjects listed in FILE, e.g. subject-split's test list")
      ->type_name("FILE");
  app.add_option("--predictions", predictions,
                 "Write per sample subject, t_s, y, yhat_<model>, p_attentive_<model> and Viterbi "
                 "attentive_<model> to FILE")
      ->type_name("FILE");
  cli::add_threads_option(app, threads);
  cli::add_output_option(app, output, "The table (CSV), or - for stdout");
  cli::add_common_options(
      app,
      "Table columns: model, kind, components, free_parameters, train_log_likelihood,\n"
      "test_log_likelihood, test_samples, test_log_likelihood_per_sample, mse, r2, mse_attentive,\n"
      "r2_attentive, lambda, df, p_value (empty where it does not apply). The chi-square p-value\n"
      "is only approximate: the baseline lies on the boundary of the HMM's parameter space.\n"
      "Example: arousal-eval --model gauss.json --model hmm.json samples.csv --subjects test.txt");
  return cli::run_tool(app, argc, argv, [&] {
    std::vector<io::NamedFile> read = cli::named_files("samples", inputs);
    for (const io::NamedFile& m : cli::named_files("--model", model_files)) read.push_back(m);
    read.push_back({"--subjects", subjects});
    cli::check_files(read, {{"-o", output}, {"--predictions", predictions}});
    std::vector<model::NamedModel> models;
    const std::vector<std::string> names = cli::stem_names(model_files, "models");
    for (std::size_t m = 0; m < model_files.size(); ++m)
      models.push_back({names[m], model::read_model(model_files[m])});
    const model::Dataset data = model::load_samples(inputs, subjects);
    std::vector<model::Evaluation> evals;
    for (const model::NamedModel& m : models)
      evals.push_back(model::evaluate(m.model, data, threads));
    io::OutputSet outputs;
    if (!predictions.empty())
      outputs.add_text(predictions, model::predictions_csv(models, evals, data));
    outputs.add_text(output, model::comparison_csv(models, evals, data));
    outputs.commit();
    io::info("evaluated " + io::count_of(models.size(), "model") + " on " +
             io::count_of(data.size(), "sample") + " of " +
             io::count_of(data.subject_count(), "subject"));
  });
}
