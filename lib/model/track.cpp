#include "model/track.hpp"

#include <ostream>

#include "io/csv.hpp"
#include "io/error.hpp"

namespace saferoute::model {
namespace {

const std::vector<io::CsvColumn> kColumns{{"subject", 0},     {"t_s", 6},
                                          {"y", 6},           {"predicted_y", 6},
                                          {"p_attentive", 6}, {"log_likelihood", 6}};

}  // namespace

Tracker::Tracker(const ArousalModel& model)
    : model_(model),
      basis_(model.basis()),
      phi_(static_cast<Eigen::Index>(basis_.size())),
      emissions_(model.parameters),
      filter_(model.parameters) {}

Tracker::Estimate Tracker::update(const SampleStream::Sample& s) {
  Estimate e;
  e.predicted = model_.predict(s.x, basis_, phi_);
  if (!model_.has_likelihood()) return e;  // the simulator's truth: a prediction only
  const double log_attentive = emissions_.log_attentive(s.y, e.predicted);
  if (model_.kind == ModelKind::gaussian) {
    // The baseline is the HMM that is always attentive: i.i.d. Gaussian samples.
    if (s.new_subject) gaussian_log_likelihood_ = 0.0;
    gaussian_log_likelihood_ += log_attentive;
    e.p_attentive = 1.0;
    e.log_likelihood = gaussian_log_likelihood_;
    return e;
  }
  if (s.new_subject) filter_.restart();
  filter_.step(log_attentive, emissions_.log_distracted(s.y));
  e.p_attentive = filter_.attentive();
  e.log_likelihood = filter_.log_likelihood();
  return e;
}

std::size_t track_stream(std::istream& in, const std::string& source, std::ostream& out,
                         const ArousalModel& model) {
  SampleStream samples(in, source);
  Tracker tracker(model);
  out << io::CsvWriter(kColumns).text() << std::flush;
  std::size_t count = 0;
  while (const std::optional<SampleStream::Sample> s = samples.next()) {
    const Tracker::Estimate e = tracker.update(*s);
    io::CsvWriter row(kColumns, false);
    row.add(s->subject)
        .add(s->t_s)
        .add(s->y)
        .add(e.predicted)
        .add(e.p_attentive)
        .add(e.log_likelihood);
    row.end_row();
    samples.answer(out, row.text());
    ++count;
  }
  return count;
}

}  // namespace saferoute::model
