// eda-preprocess: skin conductance -> tonic, phasic and the phasic driver.
#include "cli/tool.hpp"
#include "eda/highpass.hpp"
#include "eda/recording.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"

using namespace saferoute;

int main(int argc, char** argv) {
  CLI::App app{
      "Decompose skin conductance into tonic and phasic parts and the phasic driver (the\n"
      "'phasic activation'). cda: Continuous Decomposition Analysis (Benedek & Kaernbach 2010),\n"
      "re-implemented; highpass: a zero-phase 0.05 Hz Butterworth split (NeuroKit2's default).",
      "eda-preprocess"};
  std::string input = "-", output = "-", report, method = "cda", column = "sc_uS";
  double rate = 0.0;
  eda::CdaOptions cda;
  eda::HighpassOptions hp;
  bool fixed_tau = false;
  app.add_option("input", input, "Skin conductance CSV, or - for stdin")
      ->type_name("FILE")
      ->capture_default_str();
  app.add_option("--column", column, "The conductance column (uS)")
      ->type_name("NAME")
      ->capture_default_str();
  app.add_option("--rate", rate,
                 "Sampling rate in Hz when there is no t_s column (any positive rate); without "
                 "it the rate comes from t_s")
      ->type_name("HZ")
      ->check(cli::quiet(CLI::PositiveNumber));
  app.add_option("--method", method, "cda or highpass")
      ->type_name("NAME")
      ->check(CLI::IsMember({"cda", "highpass"}))
      ->capture_default_str();
  app.add_option("--tau1", cda.tau1_s, "Bateman rise time constant in s (cda: the starting value)")
      ->type_name("S")
      ->check(cli::quiet(CLI::PositiveNumber))
      ->capture_default_str();
  app.add_option("--tau2", cda.tau2_s, "Bateman decay time constant in s, > tau1")
      ->type_name("S")
      ->check(cli::quiet(CLI::PositiveNumber))
      ->capture_default_str();
  app.add_flag("--fixed-tau", fixed_tau, "cda: use tau1, tau2 as given instead of fitting them");
  app.add_option("--cutoff", hp.cutoff_hz, "highpass: cutoff frequency in Hz")
      ->type_name("HZ")
      ->check(cli::quiet(CLI::PositiveNumber))
      ->capture_default_str();
  app.add_option("-o,--output", output,
                 "t_s, sc_uS, tonic_uS, phasic_uS, driver (uS/s) as CSV, or - for stdout")
      ->type_name("FILE")
      ->capture_default_str();
  app.add_option("--report", report,
                 "Write the method, tau, fit criteria and the SCR list (JSON, "
                 "schemas/eda-report.schema.json)")
      ->type_name("FILE");
  cli::add_common_options(app,
                          "Example: eda-preprocess P01/eda.csv -o P01/phasic.csv --report "
                          "P01/eda-report.json");
  return cli::run_tool(app, argc, argv, [&] {
    if (!(cda.tau1_s < cda.tau2_s)) io::fail_usage("--tau1 must be below --tau2");
    const eda::Recording recording = eda::read_recording(input, column, rate);
    cda.fit_tau = !fixed_tau;
    hp.tau1_s = cda.tau1_s;
    hp.tau2_s = cda.tau2_s;
    const eda::Decomposition d = method == "cda"
                                     ? eda::cda(recording.sc_uS, recording.rate_hz, cda)
                                     : eda::highpass(recording.sc_uS, recording.rate_hz, hp);
    const io::Json options = {
        {"fit_tau", method == "cda" && cda.fit_tau}, {"analysis_rate_hz", cda.analysis_rate_hz},
        {"smoothing_sd_s", cda.smoothing_sd_s},      {"tonic_grid_s", cda.tonic_grid_s},
        {"tonic_window_s", cda.tonic_window_s},      {"cutoff_hz", hp.cutoff_hz}};
    if (!report.empty()) io::write_json(report, eda::report_json(method, recording, d, options));
    io::write_text(output, eda::decomposition_csv(recording, d));
    io::info(method + ": tau " + io::format_general(d.tau1_s, 4) + ", " +
             io::format_general(d.tau2_s, 4) + " s, " + std::to_string(d.scrs.size()) + " SCRs");
  });
}
