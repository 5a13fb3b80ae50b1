#include "model/track.hpp"

#include <algorithm>
#include <ostream>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "signal/resample.hpp"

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

LivePhasic::LivePhasic(std::istream& in, std::string source, std::string column, double window_s,
                       double scale)
    : rows_(in, source),
      source_(std::move(source)),
      column_(std::move(column)),
      half_(window_s / 2.0),
      scale_(scale) {
  for (const std::string& name : {std::string("t_s"), column_})
    rows_.header().column_index(name);  // both there
}

bool LivePhasic::read_one() {
  const std::optional<io::CsvTable> row = rows_.next();
  if (!row) return false;
  const double t = row->numbers("t_s", io::range::time).front();
  if (!t_.empty() && !(t > t_.back()))
    io::fail_data("t_s does not increase", {source_, rows_.line()});
  t_.push_back(t);
  v_.push_back(row->numbers(column_, io::range::phasic).front());
  return true;
}

double LivePhasic::y_at(double t_s) {
  while (!ended_ && (t_.empty() || t_.back() < t_s + half_)) ended_ = !read_one();
  if (t_.empty()) io::fail_data("no phasic signal", {source_});
  if (t_s - half_ > t_.back() || t_s + half_ < t_.front())
    io::fail_data("the phasic signal (" + io::format_general(t_.front(), 10) + " to " +
                      io::format_general(t_.back(), 10) + " s) does not reach the sample at " +
                      io::format_general(t_s, 10) + " s",
                  {source_});
  const double y = signal::interval_mean(t_, v_, std::vector<double>{t_s}, 2.0 * half_).front();
  // Later samples (later t) need the signal from t - w/2 on, and one point before it.
  const auto first = std::lower_bound(t_.begin(), t_.end(), t_s - half_) - t_.begin();
  if (first > 1024) {
    t_.erase(t_.begin(), t_.begin() + first - 1);
    v_.erase(v_.begin(), v_.begin() + first - 1);
  }
  return y / scale_;
}

std::size_t track_stream(std::istream& in, const std::string& source, std::ostream& out,
                         const ArousalModel& model, LivePhasic* phasic) {
  SampleStream samples(in, source, phasic == nullptr);
  Tracker tracker(model);
  out << io::CsvWriter(kColumns).text() << std::flush;
  std::size_t count = 0;
  while (std::optional<SampleStream::Sample> s = samples.next()) {
    if (phasic != nullptr) s->y = phasic->y_at(s->t_s);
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
