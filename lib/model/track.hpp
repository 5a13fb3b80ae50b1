// Attention and arousal live: each sample, as it arrives, gives the model's predicted
// arousal f_beta(x) and the HMM's filtered P(attentive | the subject's samples so far) by
// the forward recursion, in O(1) per sample; the baseline's P(attentive) is 1 by
// definition, and the simulator's truth (no likelihood) has none.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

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

// The live loop: samples from `in` (SampleStream; `source` names it), and for each one
// row on `out`, written before the next sample is read and flushed whenever the next one
// has not arrived yet (so a live reader has every row at once, a file costs no flush per row):
// subject, t_s, y, predicted_y, p_attentive, log_likelihood (empty where the model has none).
// Returns the number of samples.
std::size_t track_stream(std::istream& in, const std::string& source, std::ostream& out,
                         const ArousalModel& model);

}  // namespace saferoute::model
