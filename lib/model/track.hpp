// Attention and arousal live: each sample, as it arrives, gives the model's predicted
// arousal f_beta(x) and the HMM's filtered P(attentive | the subject's samples so far) by
// the forward recursion, in O(1) per sample; the baseline's P(attentive) is 1 by
// definition, and the simulator's truth (no likelihood) has none.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "model/dataset.hpp"
#include "model/hmm.hpp"
#include "model/model.hpp"

namespace saferoute::model {

class Tracker {
 public:
  explicit Tracker(const ArousalModel& model);
  struct Estimate {
    double predicted = 0.0;                // f_beta(x), in the units of y
    std::optional<double> p_attentive;     // filtered
    std::optional<double> log_likelihood;  // of the subject's samples so far
  };
  // A sample with new_subject starts a new sequence (pi applies again).
  Estimate update(const SampleStream::Sample& sample);

 private:
  const ArousalModel& model_;
  PolynomialBasis basis_;
  Eigen::VectorXd phi_;
  EmissionModel emissions_;
  ForwardFilter filter_;
  double gaussian_log_likelihood_ = 0.0;
};

// y from a phasic signal that arrives live (eda-track's output, or any CSV with t_s and
// the column): as feature-extract computes it, the signal's mean over [t - w/2, t + w/2]
// (its piecewise-linear interpolant) divided by `scale` (feature-extract's y scale, the
// `#` line of its output). A sample's y is known once the signal reaches t + w/2: y_at
// reads the signal as far as that (it blocks on a live one), and keeps only what later
// samples can still need.
class LivePhasic {
 public:
  LivePhasic(std::istream& in, std::string source, std::string column, double window_s,
             double scale);
  // Error(data) where the signal does not reach back to t - w/2 or has ended before it.
  double y_at(double t_s);

 private:
  bool read_one();  // false at the end of the signal

  io::CsvStream rows_;
  std::string source_, column_;
  double half_, scale_;
  std::vector<double> t_, v_;
  bool ended_ = false;
};

// The live loop: samples from `in` (SampleStream; `source` names it), and for each one
// row on `out`, written before the next sample is read and flushed whenever the next one
// has not arrived yet (so a live reader has every row at once, a file costs no flush per row):
// subject, t_s, y, predicted_y, p_attentive, log_likelihood (empty where the model has none).
// Returns the number of samples.
// With `phasic`, each sample's y is phasic->y_at(t_s) (the samples' own y column may then
// be left out) and its row comes out once the signal has reached that far.
std::size_t track_stream(std::istream& in, const std::string& source, std::ostream& out,
                         const ArousalModel& model, LivePhasic* phasic = nullptr);

}  // namespace saferoute::model
