// model.json (schemas/model.schema.json): what hmm-fit writes, arousal-eval and path-plan
// read.
#pragma once

#include <string>

#include "io/json.hpp"
#include "model/model.hpp"

namespace saferoute::model {

inline constexpr const char* kModelFormat = "saferoute-arousal-model";
inline constexpr int kModelFormatVersion = 1;

io::Json model_to_json(const ArousalModel& model);
// Error(data) naming the source and member for a document of another format or kind,
// features other than feature-extract's, a basis that disagrees with its degree,
// probabilities that do not sum to one, or non-positive standard deviations.
ArousalModel model_from_json(const io::Json& document, const std::string& source);
ArousalModel read_model(const std::string& path);

}  // namespace saferoute::model
