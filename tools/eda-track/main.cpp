// eda-track: skin conductance decomposed live, each sample written once it is final.
#include <iostream>

#include "cli/tool.hpp"
#include "eda/live.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
#include "io/output.hpp"

using namespace saferoute;

int main(int argc, char** argv) {
  cli::use_own_stdin_buffer();
  CLI::App app{
      "Decompose skin conductance live: read samples as they arrive (a pipe from an\n"
      "amplifier's driver, or a file) and write each one's tonic and phasic parts and phasic\n"
      "driver once it is final: Ledalab's CDA at fixed time constants on the last --window\n"
      "seconds, redone every --step seconds, each sample final --lag seconds after it (the\n"
      "last --lag seconds at the input's end). The output is eda-preprocess's phasic CSV, for\n"
      "feature-extract --phasic or arousal-track --phasic.",
      "eda-track"};
  std::string input = "-", output = "-";
  eda::LiveOptions options;
  app.add_option("input", input,
                 "Skin conductance CSV (t_s in s, evenly spaced; sc_uS in uS), or - for stdin")
      ->type_name("FILE")
      ->capture_default_str();
  app.add_option("--rate", options.rate_hz,
                 "Sampling rate in Hz, 1 to 100000 (default: from the first two rows' t_s); "
                 "every t_s must lie on its grid to 1% of a period")
      ->type_name("HZ")
      ->check(cli::within(io::range::eda_rate));
  app.add_option("--tau1", options.cda.tau1_s,
                 "Rise time constant of the Bateman response in s, 0.01 to 100 (e.g. the one "
                 "eda-preprocess fitted on an earlier recording of the same person)")
      ->type_name("S")
      ->check(cli::real(0.01, 100.0))
      ->capture_default_str();
  app.add_option("--tau2", options.cda.tau2_s, "Decay time constant in s, > tau1, up to 100")
      ->type_name("S")
      ->check(cli::real(0.01, 100.0))
      ->capture_default_str();
  app.add_option("--lag", options.lag.lag_s,
                 "How far in s the decomposition of a sample may look ahead, 0 to 600: the "
                 "output's delay (the driver's correlation with the offline one is 0.93 at "
                 "1 s, 0.99 at 20 s)")
      ->type_name("S")
      ->check(cli::real(0.0, 600.0))
      ->capture_default_str();
  app.add_option("--window", options.lag.window_s,
                 "How far back in s each decomposition looks, 10 to 3600 (at least CDA's "
                 "shortest recording, 60 s at the default time constants, is used)")
      ->type_name("S")
      ->check(cli::real(10.0, 3600.0))
      ->capture_default_str();
  app.add_option("--step", options.lag.step_s,
                 "How often in s the window moves, 0.01 to 60: samples come out in steps of it")
      ->type_name("S")
      ->check(cli::real(0.01, 60.0))
      ->capture_default_str();
  cli::add_output_option(
      app, output,
      "t_s (s), sc_uS, tonic_uS, phasic_uS (uS), driver (uS/s) (CSV); - streams each step's "
      "rows to stdout as they become final, a FILE is written atomically at the end");
  cli::add_common_options(app,
                          "Example: amplifier-driver | eda-track --tau1 0.6 --tau2 2.4 > live.csv");
  return cli::run_tool(app, argc, argv, [&] {
    if (!(options.cda.tau2_s > options.cda.tau1_s))
      io::fail_usage("--tau2 must be greater than --tau1");
    cli::check_files({{"input", input}}, {{"-o", output}});
    io::InputStream in(input);
    std::size_t count = 0;
    io::write_streamed(output, [&](std::ostream& out) {
      count = eda::track_eda_stream(in.stream(), io::display_name(input), out, options);
    });
    io::info("decomposed " + io::count_of(count, "sample"));
  });
}
