// Random planning scenes drawn from a seed: the families the planner is measured on
// (`make bench`) and tested on, of the kinds a study's scenes are but never tuned on.
// Each scene is a problem document (schemas/problem.schema.json), so that a scene that
// fails can be written out and run with path-plan as it is.
#pragma once

#include <cstdint>

#include "io/json.hpp"

namespace saferoute::plan {

// What a family draws from (uniform unless said):
//   start and goal 60 to 100 m apart in a random direction, at rest or cruising along the
//   chord (each end on its own, half the time) at 40 to 80% of the top speed;
//   top speed 3 to 8 m/s, top acceleration 1 to 3 m/s^2;
//   1 to 5 people between 30% and 70% of the way, within 6 m of the straight line, each
//   after the first standing in a group with the one before it a third of the time
//   (1.5 to 4 m from them); seated (head at 1.2 m) or standing (1.7 m), facing a random
//   way, clearance 1.5 to 3 m; a quarter of them walking (0.5 to 1.5 m/s, any direction);
//   0 to 8 obstacles, radius 0.5 to 3 m, within 15 m of the line between 10% and 90% of
//   the way, none on a person nor within 10 m of the start or goal;
//   gamma 10 and b_a 1 to 2.5 (the model's units); degree N 8 to 16.
// 3-D: the ends at 1 to 5 m, obstacles vertical cylinders or spheres (centre 1 to 6 m).
struct SceneFamily {
  int dimension = 2;
  std::uint64_t seed = 1;
  int min_degree = 8, max_degree = 16;
  int max_people = 5, max_obstacles = 8;
};

// Scene `index` of the family: the same document for the same (family, index).
io::Json random_scene(const SceneFamily& family, std::uint64_t index);

}  // namespace saferoute::plan
