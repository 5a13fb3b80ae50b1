#include "eda/artefacts.hpp"

#include <algorithm>
#include <cmath>

#include "io/csv.hpp"
#include "io/error.hpp"

namespace saferoute::eda {
namespace {

enum Flag : unsigned char { none = 0, low = 1, high = 2, fast = 4 };

std::string reasons(unsigned char flags, const ArtefactRules& rules) {
  std::string out;
  const auto add = [&](const std::string& why) { out += (out.empty() ? "" : "; ") + why; };
  if (flags & low) add("below " + io::format_general(rules.lowest_uS, 3) + " uS");
  if (flags & high) add("above " + io::format_general(rules.highest_uS, 3) + " uS");
  if (flags & fast) add("faster than " + io::format_general(rules.fastest_uS_s, 3) + " uS/s");
  return out;
}

// The samples [begin, end) of each segment.
std::vector<std::pair<std::size_t, std::size_t>> segment_ranges(const Recording& r) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t k = 0; k < r.segment_starts.size(); ++k) {
    const std::size_t end =
        k + 1 < r.segment_starts.size() ? r.segment_starts[k + 1] : r.sc_uS.size();
    out.emplace_back(r.segment_starts[k], end);
  }
  return out;
}

// Rules 1 and 2 on the samples [b, e).
std::vector<unsigned char> sample_flags(const Recording& r, std::size_t b, std::size_t e,
                                        const ArtefactRules& rules) {
  const std::vector<double>& x = r.sc_uS;
  const auto half =
      static_cast<std::size_t>(std::max(1.0, std::round(0.5 * rules.slope_span_s * r.rate_hz)));
  std::vector<unsigned char> flags(e - b, none);
  for (std::size_t i = b; i < e; ++i) {
    unsigned char& f = flags[i - b];
    if (x[i] < rules.lowest_uS) f |= low;
    if (x[i] > rules.highest_uS) f |= high;
    const std::size_t before = i >= b + half ? i - half : b, after = std::min(e - 1, i + half);
    if (after > before &&
        std::abs(x[after] - x[before]) > rules.fastest_uS_s * (r.t_s[after] - r.t_s[before]))
      f |= fast;
  }
  return flags;
}

}  // namespace

std::vector<Artefact> find_artefacts(const Recording& r, const ArtefactRules& rules) {
  std::vector<Artefact> out;
  const auto margin = static_cast<std::size_t>(std::round(rules.margin_s * r.rate_hz));
  for (const auto& [b, e] : segment_ranges(r)) {
    const std::vector<unsigned char> flags = sample_flags(r, b, e, rules);
    // Runs of flagged samples, grown by the margin (rule 4) and merged where they meet.
    std::size_t from = 0, to = 0;
    unsigned char why = none;
    bool open = false;
    const auto close = [&] {
      out.push_back({r.t_s[from], r.t_s[to], reasons(why, rules)});
      open = false;
      why = none;
    };
    for (std::size_t i = b; i < e; ++i) {
      if (flags[i - b] == none) continue;
      const std::size_t lo = i >= b + margin ? i - margin : b, hi = std::min(e - 1, i + margin);
      if (open && lo > to + 1) close();
      if (!open) {
        from = lo;
        open = true;
      }
      to = hi;
      why |= flags[i - b];
    }
    if (open) close();
  }
  return out;
}

double flagged_seconds(const std::vector<Artefact>& artefacts) {
  double s = 0.0;
  for (const Artefact& a : artefacts) s += a.end_s - a.start_s;
  return s;
}

void repair_artefacts(Recording& r, const std::vector<Artefact>& artefacts) {
  for (const auto& [b, e] : segment_ranges(r)) {
    const auto first = r.t_s.begin() + static_cast<std::ptrdiff_t>(b);
    const auto last = r.t_s.begin() + static_cast<std::ptrdiff_t>(e);
    for (const Artefact& a : artefacts) {
      const auto i0 =
          static_cast<std::size_t>(std::lower_bound(first, last, a.start_s) - r.t_s.begin());
      const auto i1 = static_cast<std::size_t>(std::upper_bound(first, last, a.end_s) -
                                               r.t_s.begin());  // one past the last
      if (i0 >= i1) continue;                                   // another segment's
      const bool left = i0 > b, right = i1 < e;
      if (!left && !right) {
        io::fail_data("every sample of the segment from " + io::format_general(r.t_s[b], 6) +
                          " s is an artefact (" + a.reason + "): nothing is left to decompose",
                      {r.origin.file});
      }
      const double x0 = left ? r.sc_uS[i0 - 1] : r.sc_uS[i1];
      const double x1 = right ? r.sc_uS[i1] : x0;
      const double t0 = left ? r.t_s[i0 - 1] : r.t_s[i0], t1 = right ? r.t_s[i1] : t0;
      for (std::size_t i = i0; i < i1; ++i) {
        const double w = t1 > t0 ? (r.t_s[i] - t0) / (t1 - t0) : 0.0;
        r.sc_uS[i] = x0 + w * (x1 - x0);
      }
    }
  }
}

std::size_t drop_scrs_in_artefacts(Decomposition& d, const Recording& r,
                                   const std::vector<Artefact>& artefacts) {
  const double t0 = r.t_s.front();
  const auto inside = [&](double t) {
    return std::any_of(artefacts.begin(), artefacts.end(),
                       [&](const Artefact& a) { return t >= a.start_s && t <= a.end_s; });
  };
  const std::size_t before = d.scrs.size();
  std::erase_if(d.scrs,
                [&](const Scr& s) { return inside(t0 + s.onset_s) || inside(t0 + s.peak_s); });
  return before - d.scrs.size();
}

}  // namespace saferoute::eda
