// A picture of one recording's decomposition, for a researcher to look at their own data:
// skin conductance with its tonic, and the phasic driver, the event onsets with their
// measurement windows shaded and the SCRs marked at their driver peaks. Drawn by gnuplot
// (the figures' tool), PNG or PDF by the file's extension.
#pragma once

#include <string>
#include <vector>

#include "eda/artefacts.hpp"
#include "eda/cda.hpp"
#include "eda/events.hpp"
#include "eda/recording.hpp"

namespace saferoute::eda {

// Error(usage) unless an empty path or one ending in .png or .pdf: checked before any work.
void check_plot_path(const std::string& path);

// "NAME: METHOD, tau T1, T2 s, N SCRs": the title eda-preprocess gives a plot.
std::string plot_title(const std::string& name, const std::string& method, const Decomposition& d);

// The picture's bytes, in the format `path`'s extension names (the file is not written:
// that is the caller's output). Error(usage) for another extension; Error(io) when gnuplot
// is missing or fails.
// Time runs from the recording's start (the start in the title: a Unix start as UTC clock
// time); each artefact is shaded, each event labelled.
std::string draw_plot(const std::string& path, const std::string& title, const Recording& recording,
                      const Decomposition& d, const std::vector<Event>& events,
                      const EventWindow& window, const std::vector<Artefact>& artefacts = {});

}  // namespace saferoute::eda
