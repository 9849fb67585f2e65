#pragma once
// A dataset's recipe: the scenario file's [dataset] and [flow] tables (this module's keys) plus
// the [world]/[camera] tables read by the simulator. Keys are documented in
// datasets/SCHEMA.md.
#include <cstdint>
#include <string>

#include "config/config.hpp"
#include "flow/variational_flow.hpp"
#include "sim/world.hpp"
#include "vision/farneback.hpp"

namespace efference::generate {

struct DatasetParams {
  std::int64_t samples = 25000;        // [dataset] samples
  std::uint64_t seed = 1;              // [dataset] seed
  std::uint64_t motion_seed = 1;       // [dataset] motion_seed: the arm's babbling (= seed)
  std::int64_t episode_samples = 500;  // [dataset] episode_samples: samples per episode
  double sample_period_s = 0.2;        // [dataset] sample_period_s: 5 Hz as in the paper
  double warmup_s = 0.0;               // [dataset] warmup_s: simulated before frame 0
  int deflate_level = 1;               // [dataset] deflate_level (fastest; 4 is ~15% smaller)
  bool flow_true = false;              // [dataset] flow_true: store /samples/flow_true
  bool test_only = false;              // [dataset] test_only: only the test part's episodes
};

// Which estimator's magnitude /samples/flow holds ([flow] method).
enum class FlowMethod {
  Farneback,    // "farneback", the default: OpenCV with the reference's parameters
  Variational,  // "variational": Horn-Schunck coarse to fine on CHOLMOD (src/flow, src/poisson)
};
const char* flow_method_name(FlowMethod m);

struct Scenario {
  sim::WorldConfig world;
  DatasetParams dataset;
  FlowMethod flow_method = FlowMethod::Farneback;  // [flow] method
  vision::FarnebackParams farneback;               // [flow] pyr_scale, levels, ...
  flow::VariationalParams variational;             // [flow] alpha, warps
  bool flow_direction = false;                     // [flow] direction: /samples/flow_direction
  float flow_scale = 52.0f;                        // [flow] scale
  std::string source;                              // the scenario file (for messages)
  std::string canonical;  // effective configuration text, stored in the file
  std::string hash;
};

// Reads every key this job uses, then cfg.finish(): an unknown key, a wrong type or an
// out-of-range value is a ConfigError naming the file, line and key, before any work.
Scenario load_scenario(const config::Config& cfg);

// Episode e covers samples [e * episode_samples, ...); the last may be shorter.
struct Episode {
  std::int64_t index = 0, first = 0, count = 0;
};
std::int64_t num_episodes(const DatasetParams& d);
Episode episode(const DatasetParams& d, std::int64_t e);

// The samples [first, samples) a file holds: all, or with test_only the collection's test
// part (data::split_index), whose episodes alone are simulated.
std::int64_t first_stored_sample(const DatasetParams& d);

}  // namespace efference::generate
