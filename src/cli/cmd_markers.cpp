#include <cstdio>

#include "attenuate/census.hpp"
#include "cli/args.hpp"
#include "core/error.hpp"

namespace efference::cli {
namespace {

int run_markers(const Args& args) {
  ArgParser p("efference markers FILE.h5 [--threads T]",
              "Counts the markers the detector finds on the raw frames of FILE.h5's test part\n"
              "(the frames attenuation edits): per frame, per board, the histogram, and false\n"
              "detections (an id that is not a board, a second quad of one id, or an id found\n"
              "away from where the background shows it), on the background too.");
  p.positional("FILE.h5", "dataset");
  p.option("threads", "T", "OpenMP threads (0 = all cores)", "1");
  if (!p.parse(args)) return 0;
  const int threads = apply_threads(p);
  const auto images = attenuate::load_detection_images(p.get("FILE.h5"));
  const auto c = attenuate::marker_census(images, threads);
  std::printf("%s: %lld test frames at %dx%d\n", p.get("FILE.h5").c_str(),
              static_cast<long long>(c.frames), images.width, images.height);
  std::printf("background: %d of %d markers found\n", c.background_found, markers::kNumMarkers);
  std::printf("markers per frame: %.3f\n", c.mean_found);
  std::printf("per board:");
  for (double r : c.board_rate) std::printf(" %.3f", r);
  std::printf("\nframes finding 0..%d:", markers::kNumMarkers);
  for (auto h : c.histogram) std::printf(" %lld", static_cast<long long>(h));
  std::printf("\nfalse detections: %lld\n", static_cast<long long>(c.false_detections));
  return 0;
}

Registrar reg{
    {"markers", "count the markers detected on a dataset's raw test frames", run_markers}};

}  // namespace
}  // namespace efference::cli
