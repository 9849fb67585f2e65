#include "generate/pipeline.hpp"

#include <omp.h>
#include <sys/statvfs.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>

#include "core/error.hpp"
#include "core/progress.hpp"
#include "core/stop.hpp"
#include "core/version.hpp"
#include "data/dataset.hpp"
#include "poisson/cholmod_solver.hpp"
#include "sim/world.hpp"
#include "vision/farneback.hpp"

namespace efference::generate {

std::string scenario_name(const Scenario& job) { return sim::to_string(job.world.scenario); }

void check_disk_space(const std::vector<const Scenario*>& jobs,
                      const std::vector<std::filesystem::path>& outs) {
  std::uint64_t need = 0;
  std::int64_t samples = 0;
  for (std::size_t i = 0; i < jobs.size() && i < outs.size(); ++i) {
    const Scenario& job = *jobs[i];
    data::DatasetInfo shape;
    shape.hi_width = job.world.image_width;
    shape.hi_height = job.world.image_height;
    shape.flow_true = job.dataset.flow_true;
    shape.flow_direction = job.flow_direction;
    const std::int64_t stored = job.dataset.samples - first_stored_sample(job.dataset);
    need += data::min_file_bytes(shape, stored, job.dataset.deflate_level);
    samples += stored;
  }
  if (outs.empty()) return;
  std::filesystem::path dir =
      outs[0].parent_path().empty() ? std::filesystem::path(".") : outs[0].parent_path();
  // A --data not created yet goes where its nearest existing parent is.
  std::error_code ec;
  while (!std::filesystem::exists(dir, ec) && dir.has_relative_path()) dir = dir.parent_path();
  if (dir.empty()) dir = ".";
  struct statvfs v {};
  if (::statvfs(dir.c_str(), &v) != 0) return;  // the writer names the problem
  const std::uint64_t free = static_cast<std::uint64_t>(v.f_bavail) * v.f_frsize;
  if (free >= need) return;
  char msg[256];
  std::snprintf(msg, sizeof msg, ": %lld samples need at least %.3g GB, and %.3g GB are free on %s",
                static_cast<long long>(samples), static_cast<double>(need) / 1e9,
                static_cast<double>(free) / 1e9, dir.c_str());
  throw IoError("cannot write " + outs[0].string() + (outs.size() > 1 ? " and the others" : "") +
                msg + " (disk full: free some space or use fewer --samples)");
}

RunResult generate_dataset(const Scenario& job, const std::filesystem::path& out,
                           const RunOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t_start = Clock::now();
  std::error_code ec;
  if (std::filesystem::is_directory(out, ec))
    throw IoError("cannot write " + out.string() + ": it is a directory");
  check_disk_space({&job}, {out});
  vision::pin_opencv_threads();
  data::register_hdf5_version();
  // Always, not only when the variational method first builds a solver: library_versions is
  // captured below, and the bytes of a file must not depend on what ran before in the process.
  register_library_version("cholmod", poisson::cholmod_version());
  sim::ensure_ode_thread();
  const BackgroundRender background = render_background(job);

  data::DatasetInfo info;
  info.scenario = scenario_name(job);
  info.seed = job.dataset.seed;
  info.config = job.canonical;
  info.config_hash = job.hash;
  info.efference_version = efference_version();
  info.library_versions = library_versions();
  info.hi_width = job.world.image_width;
  info.hi_height = job.world.image_height;
  info.episode_samples = job.dataset.episode_samples;
  info.sample_period_s = job.dataset.sample_period_s;
  info.flow_scale = job.flow_scale;
  info.flow_true = job.dataset.flow_true;
  info.flow_direction = job.flow_direction;
  // A test-only file holds the collection's test part: the episodes that cover it are
  // simulated whole (same states as in the full collection), and rows before it dropped.
  const std::int64_t first = first_stored_sample(job.dataset);
  info.test_only = job.dataset.test_only;
  info.first_sample = first;
  info.collection_samples = job.dataset.samples;
  data::WriterOptions wopt;
  wopt.deflate_level = job.dataset.deflate_level;
  // Checks the directory before any episode runs.
  data::DatasetWriter writer(out, info, background.images, wopt);

  const std::int64_t n_episodes = num_episodes(job.dataset);
  const std::int64_t first_episode = first / job.dataset.episode_samples;
  const std::int64_t stored = job.dataset.samples - first;
  const int threads = std::max(1, options.threads);
  const std::int64_t capacity = options.reorder_capacity > 0
                                    ? options.reorder_capacity
                                    : static_cast<std::int64_t>(threads) + 1;
  sim::ensure_ode_thread();  // installs the message counter before any world steps
  const sim::OdeMessages ode_before = sim::ode_messages();
  Progress progress("generate " + info.scenario, static_cast<std::uint64_t>(stored), "samples",
                    options.quiet);

  std::atomic<std::int64_t> next_episode{first_episode};
  std::mutex mu;
  std::condition_variable cv;
  std::map<std::int64_t, data::Samples> ready;  // finished, waiting for earlier episodes
  std::int64_t next_write = first_episode;
  bool abort = false;
  std::exception_ptr error;
  StageTimes total;

#pragma omp parallel num_threads(threads)
  {
    StageTimes local;
    try {
      sim::ensure_ode_thread();
      EpisodeGenerator gen(job, background);
      for (;;) {
        const std::int64_t e = next_episode.fetch_add(1);
        if (e >= n_episodes) break;
        throw_if_stop_requested("generate " + out.string(),
                                "its temporary is removed and no dataset written (generate "
                                "starts from scratch: run it again)");
        {
          // Bounded: do not run further ahead of the writer than `capacity` episodes. The
          // thread holding episode next_write never waits, so this cannot deadlock.
          std::unique_lock lock(mu);
          cv.wait(lock, [&] { return abort || e < next_write + capacity; });
          if (abort) break;
        }
        data::Samples block;
        gen.run(episode(job.dataset, e), block, local);
        std::unique_lock lock(mu);
        if (abort) break;
        ready.emplace(e, std::move(block));
        while (!ready.empty() && ready.begin()->first == next_write) {
          auto node = ready.extract(ready.begin());
          const auto t0 = Clock::now();
          const Episode ep = episode(job.dataset, node.key());
          const std::int64_t skip = std::max<std::int64_t>(0, first - ep.first);
          writer.append(node.mapped(), skip);
          local.write_s += std::chrono::duration<double>(Clock::now() - t0).count();
          progress.add(static_cast<std::uint64_t>(node.mapped().count - skip));
          ++next_write;
        }
        cv.notify_all();
      }
    } catch (...) {
      std::lock_guard lock(mu);
      if (!error) error = std::current_exception();
      abort = true;
      cv.notify_all();
    }
    std::lock_guard lock(mu);
    total.add(local);
  }
  if (error) std::rethrow_exception(error);
  const auto t0 = Clock::now();
  writer.close();
  total.write_s += std::chrono::duration<double>(Clock::now() - t0).count();
  progress.finish();
  RunResult r;
  r.stages = total;
  r.samples = stored;
  r.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  const sim::OdeMessages ode_after = sim::ode_messages();
  r.ode_messages = ode_after.count - ode_before.count;
  if (r.ode_messages > 0) r.first_ode_message = ode_after.first;
  return r;
}

}  // namespace efference::generate
