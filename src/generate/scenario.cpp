#include "generate/scenario.hpp"

#include <limits>

#include "core/error.hpp"
#include "data/split.hpp"

namespace efference::generate {

Scenario load_scenario(const config::Config& cfg) {
  Scenario job;
  job.world = sim::load_world_config(cfg);
  DatasetParams& d = job.dataset;
  d.samples = cfg.get_int("dataset.samples", d.samples, 1, 100'000'000);
  d.seed = static_cast<std::uint64_t>(cfg.get_int("dataset.seed", static_cast<std::int64_t>(d.seed),
                                                  0, std::numeric_limits<std::int64_t>::max()));
  d.motion_seed = static_cast<std::uint64_t>(cfg.get_int("dataset.motion_seed",
                                                         static_cast<std::int64_t>(d.seed), 0,
                                                         std::numeric_limits<std::int64_t>::max()));
  d.episode_samples = cfg.get_int("dataset.episode_samples", d.episode_samples, 1, 1'000'000);
  d.sample_period_s = cfg.get_double("dataset.sample_period_s", d.sample_period_s, 0.01, 10.0);
  d.warmup_s = cfg.get_double("dataset.warmup_s", d.warmup_s, 0.0, 3600.0);
  d.deflate_level = static_cast<int>(cfg.get_int("dataset.deflate_level", d.deflate_level, 0, 9));
  d.flow_true = cfg.get_bool("dataset.flow_true", d.flow_true);
  d.test_only = cfg.get_bool("dataset.test_only", d.test_only);
  if (d.test_only && d.samples < 2)
    throw ConfigError(cfg.where("dataset.samples") +
                      ": test_only needs a collection of at least 2 samples to split");

  const std::string method =
      cfg.get_string("flow.method", "farneback", {"farneback", "variational"});
  job.flow_method = method == "variational" ? FlowMethod::Variational : FlowMethod::Farneback;
  job.flow_direction = cfg.get_bool("flow.direction", job.flow_direction);
  vision::FarnebackParams& f = job.farneback;
  job.flow_scale = static_cast<float>(cfg.get_double("flow.scale", job.flow_scale, 1e-6, 1e6));
  f.pyr_scale = cfg.get_double("flow.pyr_scale", f.pyr_scale, 0.1, 0.9);
  f.levels = static_cast<int>(cfg.get_int("flow.levels", f.levels, 1, 8));
  f.winsize = static_cast<int>(cfg.get_int("flow.winsize", f.winsize, 3, 63));
  f.iterations = static_cast<int>(cfg.get_int("flow.iterations", f.iterations, 1, 100));
  f.poly_n = static_cast<int>(cfg.get_int("flow.poly_n", f.poly_n, 5, 7));
  f.poly_sigma = cfg.get_double("flow.poly_sigma", f.poly_sigma, 0.1, 10.0);
  // Read whatever the method, so a file's configuration stays valid when only the method
  // is switched; the other parameters keep their defaults (src/flow/variational_flow.hpp).
  flow::VariationalParams& v = job.variational;
  v.alpha = cfg.get_double("flow.alpha", v.alpha, 1e-4, 10.0);
  v.warps = static_cast<int>(cfg.get_int("flow.warps", v.warps, 1, 20));
  cfg.finish();
  job.source = cfg.source_name();
  job.canonical = cfg.canonical();
  job.hash = cfg.hash_hex();
  return job;
}

const char* flow_method_name(FlowMethod m) {
  return m == FlowMethod::Variational ? "variational" : "farneback";
}

std::int64_t num_episodes(const DatasetParams& d) {
  return (d.samples + d.episode_samples - 1) / d.episode_samples;
}

Episode episode(const DatasetParams& d, std::int64_t e) {
  Episode ep;
  ep.index = e;
  ep.first = e * d.episode_samples;
  ep.count = std::min(d.episode_samples, d.samples - ep.first);
  return ep;
}

std::int64_t first_stored_sample(const DatasetParams& d) {
  return d.test_only ? data::split_index(d.samples, d.episode_samples) : 0;
}

}  // namespace efference::generate
