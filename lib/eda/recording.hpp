// Skin-conductance recordings in and decompositions out: the CSV formats of eda-preprocess
// and its report (schemas/eda-report.schema.json).
#pragma once

#include <string>
#include <vector>

#include "eda/cda.hpp"
#include "io/json.hpp"

namespace saferoute::eda {

struct Recording {
  std::vector<double> t_s, sc_uS;
  double rate_hz = 0.0;
};

// The sampling rate of uniform time stamps: from their whole span, and the nearest
// multiple of 0.001 Hz when within 1e-9 of it (relative).
double rate_of(const std::vector<double>& t_s);

// A CSV with the conductance in `column` (uS) and either a t_s column of uniform time
// stamps (the rate: rate_of; a step more than 1% off their median spacing is an error
// naming the line) or, when rate_hz > 0, no time column needed (t = i / rate_hz; a t_s
// column is then ignored). Exports such as NeuroKit's have an EDA column and no time.
Recording read_recording(const std::string& path, const std::string& column, double rate_hz);

// t_s, sc_uS, tonic_uS, phasic_uS, driver (uS/s).
std::string decomposition_csv(const Recording& recording, const Decomposition& d);

// The report: method, tau, criteria, the SCR list and the run's options.
io::Json report_json(const std::string& method, const Recording& recording, const Decomposition& d,
                     const io::Json& options);

}  // namespace saferoute::eda
