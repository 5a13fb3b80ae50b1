// arousal-track: attention and arousal live, one output row per sample as it arrives.
#include <iostream>

#include "cli/tool.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
#include "model/model_json.hpp"
#include "model/track.hpp"

using namespace saferoute;

int main(int argc, char** argv) {
  // std::cin with a buffer of its own, so that the reader can tell when the next row has
  // not arrived yet (and only then flush): synchronised with stdio it reports none.
  std::ios::sync_with_stdio(false);
  CLI::App app{
      "Track attention and arousal live: read feature-extract's samples as they arrive (a pipe\n"
      "from a live extractor, or a file) and write, for each sample before the next is read,\n"
      "the model's predicted arousal f_beta(x) and, for an HMM, the filtered probability that\n"
      "the person is attentive given their samples so far (the forward recursion: constant\n"
      "work per sample), with the log-likelihood so far. A new subject id starts a new\n"
      "sequence.",
      "arousal-track"};
  std::string model_file, input = "-", output = "-";
  app.add_option("--model", model_file,
                 "The arousal model (hmm-fit's model.json; a baseline gives p_attentive 1; "
                 "vr-simulate's truth-model.json gives only the prediction)")
      ->required()
      ->type_name("FILE");
  app.add_option("samples", input,
                 "Samples CSV (subject, t_s, the 8 features and y, as feature-extract writes "
                 "them), or - for stdin")
      ->type_name("FILE")
      ->capture_default_str();
  cli::add_output_option(
      app, output,
      "subject, t_s (s), y, predicted_y, p_attentive, log_likelihood (CSV); - streams each row "
      "to stdout as its sample is read, a FILE is written atomically at the end");
  cli::add_common_options(app,
                          "Example: feature-extract P01 --phasic P01-eda.csv | arousal-track "
                          "--model hmm.json");
  return cli::run_tool(app, argc, argv, [&] {
    const model::ArousalModel model = model::read_model(model_file);
    io::InputStream in(input);
    std::size_t count = 0;
    io::write_streamed(output, [&](std::ostream& out) {
      count = model::track_stream(in.stream(), io::display_name(input), out, model);
    });
    io::info("tracked " + io::count_of(count, "sample"));
  });
}
