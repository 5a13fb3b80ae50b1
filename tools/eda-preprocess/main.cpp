// eda-preprocess: skin conductance -> tonic, phasic and the phasic driver.
#include <filesystem>

#include "cli/tool.hpp"
#include "eda/cvx.hpp"
#include "eda/events.hpp"
#include "eda/highpass.hpp"
#include "eda/plausibility.hpp"
#include "eda/plot.hpp"
#include "eda/process.hpp"
#include "eda/recording.hpp"
#include "io/csv.hpp"
#include "io/file.hpp"
#include "io/log.hpp"
#include "io/output.hpp"

using namespace saferoute;

int main(int argc, char** argv) {
  CLI::App app{
      "Decompose skin conductance into tonic and phasic parts and the phasic driver (the\n"
      "'phasic activation', uS/s). Methods: cda, Continuous Decomposition Analysis (Benedek &\n"
      "Kaernbach 2010) with tau1, tau2 fitted; cvx, cvxEDA (Greco et al. 2016), a convex QP\n"
      "with a sparse non-negative driver; highpass, a zero-phase 0.05 Hz Butterworth split\n"
      "(NeuroKit2's default). docs/methods/eda.md lists every deviation from Ledalab and\n"
      "cvxEDA.",
      "eda-preprocess"};
  std::string input = "-", output = "-", report, column = "sc_uS";
  std::string events, measures;
  double rate = 0.0;
  eda::ProcessOptions process;
  eda::ReadOptions& reading = process.reading;
  eda::CdaOptions& cda = process.cda;
  eda::CvxOptions& cvx = process.cvx;
  eda::SharedSettings shared;
  double tau1_s = cda.tau1_s, tau2_s = cda.tau2_s;
  bool fixed_tau = false;
  std::vector<double> window_s;
  app.add_option(
         "input", input,
         "Skin conductance CSV (a t_s column in s and the conductance in uS), or - for stdin")
      ->type_name("FILE")
      ->capture_default_str();
  app.add_option("--column", column,
                 "The conductance column, by name or by number (1 is the first). Default: sc_uS, "
                 "else the first column whose name says skin conductance (SC, EDA, GSR, skin "
                 "conductance; any case), e.g. EDA in NeuroKit exports")
      ->type_name("NAME|N")
      ->capture_default_str();
  app.add_option("--time-column", reading.time_column,
                 "The time column of a text export, by name or number, in the unit "
                 "--time-unit says. Default: t_s, else a column named time, time_s, timestamp "
                 "or t (any case, a unit in brackets ignored), unless --rate is given")
      ->type_name("NAME|N");
  app.add_flag("--no-header", reading.no_header,
               "The text file has no header row: its columns are numbered from 1 (a first row "
               "of numbers only is taken as data anyway). Without --column: one column is the "
               "conductance; two or more are Ledalab's text type 1, time in column 1 and "
               "conductance in column 2");
  app.add_option("--rate", rate,
                 "Sampling rate in Hz for a file without a t_s column, 1 to 100000 (also "
                 "non-integer); a file with one takes its rate from t_s (see --ignore-time)")
      ->type_name("HZ")
      ->check(cli::within(io::range::eda_rate));
  double resample = 0.0, max_gap = 1.0;
  app.add_option("--resample", resample,
                 "Bring time stamps with jitter or dropped samples onto a uniform grid of HZ, by "
                 "linear interpolation, 1 to 100000 (without it, t_s must be uniform to 1%)")
      ->type_name("HZ")
      ->check(cli::within(io::range::eda_rate));
  app.add_option("--max-gap", max_gap,
                 "With --resample: the longest step in s that is interpolated over, 0 to 3600; a "
                 "longer one splits the recording into segments, decomposed separately (each "
                 "segment's tau and SCR count in the report; segments under 10 s left out)")
      ->type_name("S")
      ->check(cli::real(0.0, 3600.0, true))
      ->capture_default_str();
  bool ignore_time = false;
  app.add_flag("--ignore-time", ignore_time,
               "With --rate: replace the file's t_s column by i / rate instead of refusing it");
  cli::add_choice_option<eda::RecordingFormat>(
      app, "--format",
      "The input's format: auto (BIDS by a *_physio.tsv[.gz] name, E4 by its two numeric "
      "first rows, else CSV), csv (also TSV, ';' with decimal commas, .gz), e4 (Empatica "
      "E4 EDA.csv: start in Unix s, rate, then the values), bids (a physio TSV with its "
      "*_physio.json sidecar: SamplingFrequency, StartTime, Columns; --column picks "
      "one, else the first saying skin conductance: SC, or holding EDA or GSR, any case), "
      "biosig (EDF, BDF, GDF, AcqKnowledge .acq by libbiosig, told "
      "by the extension: the channel labelled --column, else the first saying skin conductance; "
      "t = 0 at its "
      "start), xdf (Lab Streaming Layer by libxdf: the stream named or typed --stream, else "
      "the first saying skin conductance; its channel labelled --column, else the first "
      "saying skin conductance, else the first; time from "
      "its first time stamp, clock offsets applied, at its nominal rate), biotrace "
      "(BioTrace+/NeXus raw export: the rate from its Output rate line, the labels on line 12, "
      "the samples from line 15; told by its first line)",
      {{"auto", eda::RecordingFormat::automatic},
       {"csv", eda::RecordingFormat::csv},
       {"e4", eda::RecordingFormat::e4},
       {"bids", eda::RecordingFormat::bids},
       {"biosig", eda::RecordingFormat::biosig},
       {"xdf", eda::RecordingFormat::xdf},
       {"biotrace", eda::RecordingFormat::biotrace}},
      reading.format);
  cli::add_unit_option(app, "--time-unit", "Unit of the t_s column",
                       {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}}, reading.seconds_per_time_unit);
  app.add_option_function<std::string>(
         "--sc-unit",
         [&reading](const std::string& name) {
           reading.sc_unit = eda::parse_conductance_unit(name);
         },
         "Unit of the conductance column: uS, nS, mS or S, or a resistance in Ohm, kOhm or MOhm "
         "(converted to conductance sample by sample). Default: the unit the file states (an "
         "EDF/BDF/GDF physical dimension, a BIDS sidecar's Units, an XDF channel's unit; E4 "
         "files are uS), else uS; given, it overrides the file's, with a warning where they "
         "differ. A stated unit that is neither conductance nor resistance is refused (exit 65)")
      ->type_name("UNIT")
      ->check(CLI::IsMember({"uS", "nS", "mS", "S", "Ohm", "kOhm", "MOhm"}));
  cli::add_choice_option<eda::ArtefactHandling>(
      app, "--artefacts",
      "repair (find artefacts by Kleckner et al.'s rules: outside 0.05 to 60 uS, faster than "
      "10 uS/s over 0.25 s, and 5 s either side; interpolate across them, then decompose), "
      "flag (find them, decompose the samples as they are), or off. Either way an SCR or an "
      "event window inside one is left out; the report lists them",
      {{"repair", eda::ArtefactHandling::repair},
       {"flag", eda::ArtefactHandling::flag},
       {"off", eda::ArtefactHandling::off}},
      process.artefacts)
      ->type_name("HOW");
  cli::add_choice_option<eda::Method>(
      app, "--method", "cda, cvx or highpass",
      {{"cda", eda::Method::cda}, {"cvx", eda::Method::cvx}, {"highpass", eda::Method::highpass}},
      process.method);
  app.add_option("--tau1", tau1_s,
                 "Rise time constant of the Bateman response in s (cda: the starting value of the "
                 "fit; cvx default 0.7), 0.01 to 100")
      ->type_name("S")
      ->check(cli::real(0.01, 100.0))
      ->capture_default_str();
  app.add_option("--tau2", tau2_s,
                 "Decay time constant in s, > tau1, up to 100 (cda: the starting value; cvx "
                 "default 2)")
      ->type_name("S")
      ->check(cli::real(0.01, 100.0))
      ->capture_default_str();
  app.add_flag("--fixed-tau", fixed_tau,
               "cda: use --tau1, --tau2 as given instead of fitting them");
  cli::add_choice_option<eda::FitCriterion>(
      app, "--criterion",
      "cda: what the tau fit minimises: ledalab (Ledalab 3.4.9's own criterion, evaluated as "
      "Ledalab does: on its decimated copy, the optima compared at the full rate), or analysis "
      "(the same formula on this tool's own decomposition at its 25 Hz analysis rate: it "
      "measures the driver this tool writes)",
      {{"ledalab", eda::FitCriterion::ledalab}, {"analysis", eda::FitCriterion::analysis}},
      cda.criterion);
  app.add_option("--alpha", cvx.alpha,
                 "cvx: sparsity weight of the driver (z-scored units), 0 to 1e6")
      ->type_name("X")
      ->check(cli::real(0.0, 1e6))
      ->capture_default_str();
  app.add_option("--gamma", cvx.gamma,
                 "cvx: ridge weight of the tonic spline coefficients, 0 to 1e6")
      ->type_name("X")
      ->check(cli::real(0.0, 1e6))
      ->capture_default_str();
  app.add_option("--knots", cvx.knot_spacing_s,
                 "cvx: spacing of the tonic spline's knots in s, 0.1 to 10000")
      ->type_name("S")
      ->check(cli::real(0.1, 1e4))
      ->capture_default_str();
  app.add_option("--cutoff", process.highpass.cutoff_hz,
                 "highpass: cutoff frequency in Hz, above 0 and up to 1000")
      ->type_name("HZ")
      ->check(cli::real(0.0, 1e3, true))
      ->capture_default_str();
  cli::add_output_option(
      app, output,
      "t_s, sc_uS, tonic_uS, phasic_uS (uS) and driver (uS/s) as CSV, or - for stdout");
  app.add_option("--report", report,
                 "Write the method, tau, fit criteria or QP optimum and the SCR list (JSON, "
                 "schemas/eda-report.schema.json)")
      ->type_name("FILE");
  app.add_option(
         "--events", events,
         "Events file (CSV or TSV): BIDS's onset (s), or onset_s or start_s, on the "
         "recording's clock; the label from trial_type, label, flight or trial; every other "
         "column is carried into --measures; E4's tags.csv (Unix times, no header) too; an "
         "event outside the recording is left out with a warning, and when all are, the run "
         "fails (exit 65); needs --measures")
      ->type_name("FILE");
  app.add_option("--events-from", reading.events_column,
                 "The recording's own column of event markers (CSV, TSV, text, BIDS physio), "
                 "by name or number: each non-empty cell that is not 0 is an event at its row's "
                 "time, labelled with the cell (Ledalab's text type 1 column 3, BioTrace's "
                 "Events); for an XDF file, a marker stream by name or type; instead of --events; "
                 "needs --measures")
      ->type_name("NAME|N");
  app.add_option("--stream", reading.stream,
                 "xdf: the stream's name or type (default: the first whose name or type says skin "
                 "conductance: SC, or holding EDA or GSR, any case)")
      ->type_name("NAME");
  std::string plot, batch, plots;
  int threads = 0;
  app.add_option(
         "--batch", batch,
         "Decompose every recording of folder DIR and the folders below it (CSV, TSV, text, "
         ".gz, E4, BIDS physio, EDF, BDF, GDF, .acq, XDF) into -o OUTDIR: <name>.csv and "
         "<name>.json each, under the same folders, with its events (BIDS's *_events.tsv "
         "beside a *_physio file, <name>_events.tsv or .csv, else --events for all), and "
         "OUTDIR/summary.csv, one row per recording and event and one per file skipped, with "
         "the reason; a recording that fails is reported and the others go on, and the run "
         "then exits with 65")
      ->type_name("DIR");
  cli::add_threads_option(app, threads);
  app.add_option("--plots", plots,
                 "With --batch: draw each recording into OUTDIR/<name>.png or .pdf as --plot does")
      ->type_name("FORMAT")
      ->check(CLI::IsMember({"png", "pdf"}));
  app.add_option("--plot", plot,
                 "Draw the recording (FILE.png or FILE.pdf, by gnuplot): SC and tonic, the phasic "
                 "driver with the SCRs of at least --scr-min at their peaks, and with --events the "
                 "onsets and their measurement windows")
      ->type_name("FILE");
  app.add_option("--measures", measures,
                 "Write Ledalab's event-related measures per event window as CSV: SCR count by "
                 "driver peak, latency of the first peak (s), amplitude sum (uS), ISCR (uS), mean "
                 "and max driver (uS/s), mean tonic (uS), the trough-to-peak count, latency and "
                 "sum, and the global mean SC and largest rise (uS)")
      ->type_name("FILE");
  app.add_option("--window", window_s,
                 "Event window after each onset, FROM,TO in s, -3600 to 3600 (default 1,4)")
      ->type_name("FROM,TO")
      ->check(cli::real(-3600.0, 3600.0))
      ->delimiter(',')
      ->expected(2);
  app.add_option("--scr-min", shared.scr.min_amplitude_uS,
                 "Smallest SCR amplitude (uS) listed in the report and counted in an event "
                 "window, every method: the peak of the impulse's reconvolved response (0.01 uS: "
                 "the field's usual threshold), 0 to 100")
      ->type_name("US")
      ->check(cli::real(0.0, 100.0))
      ->capture_default_str();
  app.add_option("--scr-gap", shared.scr.merge_gap_s,
                 "Driver impulses separated only by near-zero driver (|driver| <= 0.001 uS/s) "
                 "for less than this are one SCR (a burst of cvx's spikes), s, 0 to 60")
      ->type_name("S")
      ->check(cli::real(0.0, 60.0))
      ->capture_default_str();
  cli::add_common_options(app,
                          "Example: eda-preprocess P01/eda.csv -o P01/phasic.csv --report "
                          "P01/eda-report.json --events P01/events.csv --measures P01/scr.csv");
  return cli::run_tool(app, argc, argv, [&] {
    const bool has_events = !events.empty() || !reading.events_column.empty();
    if (batch.empty() && has_events != !measures.empty())
      io::fail_usage("--events (or --events-from) and --measures go together");
    if (batch.empty() && !plots.empty())
      io::fail_usage("--plots goes with --batch (one recording: --plot FILE)");
    if (!batch.empty() && (input != "-" || !measures.empty() || !report.empty() || !plot.empty()))
      io::fail_usage(
          "--batch takes a folder instead of a recording, and writes its own reports "
          "and summary into -o OUTDIR");
    if (!window_s.empty()) {
      process.window.from_s = window_s[0];
      process.window.to_s = window_s[1];
      if (!(process.window.from_s < process.window.to_s))
        io::fail_usage("--window: FROM must be below TO");
    }
    if (app.count("--tau1") != 0) shared.tau1_s = tau1_s;
    if (app.count("--tau2") != 0) shared.tau2_s = tau2_s;
    eda::apply_shared(process, shared);
    reading.column = column;
    reading.rate_hz = rate;
    reading.ignore_time = ignore_time;
    reading.resample_hz = resample;
    reading.max_gap_s = max_gap;
    cda.fit_tau = !fixed_tau;
    cda.threads = threads;  // the tau fit's starts (with --batch, the recordings instead)
    if (!batch.empty()) {
      if (output == "-") io::fail_usage("--batch needs -o OUTDIR, the folder to write into");
      const eda::BatchCounts n =
          eda::process_folder(batch, output, events, process, threads, plots);
      const std::string counts = std::to_string(n.decomposed) + " decomposed, " +
                                 std::to_string(n.skipped) + " skipped, " +
                                 std::to_string(n.failed) + " failed";
      if (n.failed > 0) {
        io::fail_data(std::to_string(n.failed) + " of " + std::to_string(n.decomposed + n.failed) +
                          " recordings failed (the others are written; " + counts + ")",
                      {batch});
      }
      io::info("processed the folder " + batch + " into " + output + ": " + counts);
      return;
    }
    eda::check_plot_path(plot);
    std::vector<io::NamedFile> read = cli::named_files("input", eda::files_read(input, reading));
    read.push_back({"--events", events});
    cli::check_files(
        read, {{"-o", output}, {"--report", report}, {"--measures", measures}, {"--plot", plot}});
    cli::prefault_heap(eda::working_memory_bytes(input));
    const eda::Processed processed = eda::process_recording(input, events, process);
    const eda::Recording& recording = processed.recording;
    const eda::Decomposition& d = processed.decomposition;
    const eda::EventFile& event_file = processed.events;
    const std::vector<eda::EventMeasures>& per_event = processed.measures;
    const std::string method = eda::method_name(process.method);
    // All outputs or none; the plot first: if gnuplot fails, no other output is written.
    io::OutputSet outputs;
    if (!plot.empty()) {
      outputs.add_text(
          plot, eda::draw_plot(
                    plot,
                    eda::plot_title(input == "-" ? std::string("stdin") : io::display_name(input),
                                    method, d),
                    recording, d, event_file.events, process.window, processed.artefacts));
    }
    if (!report.empty()) {
      outputs.add_text(report, io::json_text(eda::report_of(processed, process), report));
    }
    if (!measures.empty())
      outputs.add_text(measures, eda::event_measures_csv(per_event, event_file.other_columns));
    outputs.add_generated(
        output, [&](std::ostream& out) { eda::write_decomposition_csv(out, recording, d); });
    outputs.commit();
    io::info(method + ": tau " + io::format_general(d.tau1_s, 4) + ", " +
             io::format_general(d.tau2_s, 4) + " s, " + std::to_string(d.scrs.size()) + " SCRs (" +
             io::format_general(eda::scrs_per_minute(recording, d), 3) + " per minute)" +
             (processed.segments.empty() ? ""
                                         : " in " + std::to_string(processed.segments.size()) +
                                               " segments (tau: the longest's)") +
             "; " + io::format_general(recording.t_s.back() - recording.t_s.front(), 5) + " s at " +
             io::format_general(recording.rate_hz, 6) + " Hz, " + recording.origin.format +
             " channel '" + recording.origin.channel + "' in " + recording.origin.unit);
  });
}
