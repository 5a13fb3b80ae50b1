#include "eda/fixed_lag.hpp"

#include <algorithm>
#include <cmath>

namespace saferoute::eda {
namespace {

std::size_t samples_in(double seconds, double rate_hz) {
  return static_cast<std::size_t>(std::llround(seconds * rate_hz));
}

}  // namespace

FixedLagDecomposer::FixedLagDecomposer(double rate_hz, CdaOptions options,
                                       const FixedLagOptions& lag)
    : rate_hz_(rate_hz), options_(options) {
  options_.fit_tau = false;
  // CDA needs a few tonic windows: before that much has arrived nothing is final.
  const std::size_t shortest = samples_in(cda_minimum_s(options_), rate_hz);
  span_ = std::max(samples_in(lag.window_s, rate_hz), shortest);
  behind_ = samples_in(lag.lag_s, rate_hz);
  step_ = std::max<std::size_t>(samples_in(lag.step_s, rate_hz), 1);
  next_end_ = std::max(step_, shortest);
}

std::vector<FinalSample> FixedLagDecomposer::push(double sc_uS) {
  recent_.push_back(sc_uS);
  if (received() < next_end_) return {};
  next_end_ += step_;
  return decompose(received() > behind_ ? received() - behind_ : 0);
}

// At the recording's end every sample left is final: nothing more will arrive.
std::vector<FinalSample> FixedLagDecomposer::finish() {
  return decompose(received());
}

std::vector<FinalSample> FixedLagDecomposer::decompose(std::size_t final_end) {
  std::vector<FinalSample> out;
  if (final_end <= done_) return out;
  const std::size_t end = received(), begin = end > span_ ? end - span_ : 0;
  const std::vector<double> part(recent_.begin() + static_cast<std::ptrdiff_t>(begin - offset_),
                                 recent_.end());
  const Decomposition d = cda(part, rate_hz_, options_);
  for (std::size_t i = std::max(done_, begin); i < final_end; ++i)
    out.push_back({i, d.driver[i - begin], d.tonic_uS[i - begin], d.phasic_uS[i - begin]});
  done_ = final_end;
  // The next window begins at this one's begin or later (finish() may come right after):
  // the samples before it go, now and then rather than on every step.
  if (begin > offset_ + span_) {
    recent_.erase(recent_.begin(), recent_.begin() + static_cast<std::ptrdiff_t>(begin - offset_));
    offset_ = begin;
  }
  return out;
}

std::vector<double> fixed_lag_driver(const std::vector<double>& sc_uS, double rate_hz,
                                     CdaOptions options, const FixedLagOptions& lag) {
  FixedLagDecomposer decomposer(rate_hz, options, lag);
  std::vector<double> driver(sc_uS.size(), 0.0);
  const auto take = [&](const std::vector<FinalSample>& final) {
    for (const FinalSample& f : final) driver[f.index] = f.driver;
  };
  for (double v : sc_uS) take(decomposer.push(v));
  take(decomposer.finish());
  return driver;
}

}  // namespace saferoute::eda
