// Figs. 5 and 6: the model's prediction over a test part (nn::Model::predict with the learned
// weights), a window picked by the arm's truth, the attenuation of its frames
// (vision::attenuate, as the detector's), and analysis/figures.py drawing the five rows from
// the arrays written here as .npy (removed once drawn).
#include "report/sequence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/split.hpp"
#include "report/paper_figures.hpp"
#include "train/checkpoint.hpp"
#include "train/loader.hpp"
#include "train/trainer.hpp"
#include "vision/attenuate.hpp"

namespace efference::report {
namespace {

namespace fs = std::filesystem;
constexpr int kPixels = nn::kImage * nn::kImage;

// NumPy's .npy format, version 1.0: magic, header length, a dict padded to 64 bytes, data.
void write_npy(const fs::path& path, const char* dtype, const std::vector<int>& shape,
               const void* data, std::size_t bytes) {
  std::string dims;
  for (int d : shape) dims += std::to_string(d) + ", ";
  std::string header =
      "{'descr': '" + std::string(dtype) + "', 'fortran_order': False, 'shape': (" + dims + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out.append(static_cast<const char*>(data), bytes);
  write_file_atomic(path, out);
}

// Everything about the test part the windows need, and the model's answer on each frame.
struct TestPart {
  std::int64_t begin = 0;  // first sample of the part in the file
  std::vector<std::int32_t> episode;
  std::vector<double> time, arm_share, arm_moving;
  std::vector<float> flow, predicted, miw;  // (N,32,32), (N,32,32), (N,3)
};

TestPart predict_test_part(const train::Checkpoint& c, const fs::path& checkpoint,
                           const fs::path& data, const std::string& scaling) {
  nn::Model model = train::model_from_checkpoint(c, checkpoint);
  train::SampleSet test = train::load_part(data, train::Part::Test, true);
  train::scale_inputs(test, train::parse_scaling(scaling));
  const data::DatasetInfo info = data::read_info(data);
  TestPart t;
  const auto [begin, end] = data::part_range(info, data::Part::Test);
  t.begin = begin;
  const data::Samples meta = data::read_samples(data, begin, end - begin, false);
  if (meta.count != test.count)
    throw InputError(data.string() + ": the test part's /samples/episode has " +
                     std::to_string(meta.count) + " rows, its images " +
                     std::to_string(test.count));
  t.episode = meta.episode;
  t.time = meta.time;
  t.flow = test.flow;
  const auto n = static_cast<std::size_t>(test.count);
  t.predicted.resize(n * kPixels);
  t.miw.resize(n * 3);
  train::BatchBuffer buf(256);
  for (std::int64_t f = 0; f < test.count; f += 256) {
    const int k = static_cast<int>(std::min<std::int64_t>(256, test.count - f));
    model.predict(buf.range(test, f, k), t.predicted.data() + f * kPixels, t.miw.data() + f * 3);
  }
  const data::Background bg = data::read_background(data);
  if (bg.image.size() != static_cast<std::size_t>(kPixels))
    throw InputError(data.string() + ": /background/image is not 32x32");
  t.arm_share.resize(n);
  t.arm_moving.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    int shown = 0, moved = 0;
    for (int k = 0; k < kPixels; ++k) {
      shown += test.image[i * kPixels + k] != bg.image[k];
      moved += test.source[i * kPixels + k] == 1;
    }
    t.arm_share[i] = static_cast<double>(shown) / kPixels;
    t.arm_moving[i] = static_cast<double>(moved) / kPixels;
  }
  return t;
}

double mean_of(const float* x, int n) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += x[i];
  return s / n;
}

constexpr const char* kWindowHeader =
    "frame,sample,episode,time_s,arm_share,arm_moving,miw_visual,miw_proprio,miw_motor,"
    "flow_mean,predicted_mean,mask_share\n";

// The window's frames at the detection resolution, attenuated, as CSV and .npy arrays.
std::vector<fs::path> write_window(const TestPart& t, const fs::path& data, const Window& w,
                                   Crossing kind, const fs::path& out, const fs::path& arrays,
                                   float threshold) {
  const data::Samples hi = data::read_samples(data, t.begin + w.first, w.frames, true);
  const data::Background bg = data::read_background(data);
  const int wd = hi.hi_width, ht = hi.hi_height;
  const std::size_t px = static_cast<std::size_t>(wd) * ht;
  if (hi.image_hi.size() != px * w.frames || bg.image_hi.size() != px)
    throw InputError(data.string() + ": /samples/image_hi or /background/image_hi is not " +
                     std::to_string(ht) + "x" + std::to_string(wd) + " per image");
  std::vector<std::uint8_t> att(px * w.frames);
  std::vector<float> up(px);
  std::string csv = kWindowHeader;
  for (int k = 0; k < w.frames; ++k) {
    const std::size_t i = static_cast<std::size_t>(w.first + k);
    const float* pred = t.predicted.data() + i * kPixels;
    vision::attenuate(hi.image_hi.data() + k * px, bg.image_hi.data(), wd, ht, pred, threshold,
                      att.data() + k * px);
    vision::resize_bilinear(pred, nn::kImage, nn::kImage, up.data(), wd, ht);
    const auto masked = std::count_if(up.begin(), up.end(), [&](float v) { return v > threshold; });
    char b[320];
    std::snprintf(b, sizeof b, "%d,%lld,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", k,
                  static_cast<long long>(t.begin) + static_cast<long long>(i), t.episode[i],
                  t.time[i], t.arm_share[i], t.arm_moving[i], t.miw[i * 3], t.miw[i * 3 + 1],
                  t.miw[i * 3 + 2], mean_of(t.flow.data() + i * kPixels, kPixels),
                  mean_of(pred, kPixels), static_cast<double>(masked) / static_cast<double>(px));
    csv += b;
  }
  const std::string name = to_string(kind);
  const fs::path csv_path = out / (name + ".csv");
  write_file_atomic(csv_path, csv);
  fs::create_directories(arrays);
  const std::size_t cells = static_cast<std::size_t>(w.frames) * kPixels;
  const std::size_t first = static_cast<std::size_t>(w.first) * kPixels;
  write_npy(arrays / "image.npy", "|u1", {w.frames, ht, wd}, hi.image_hi.data(), px * w.frames);
  write_npy(arrays / "attenuated.npy", "|u1", {w.frames, ht, wd}, att.data(), att.size());
  write_npy(arrays / "flow.npy", "<f4", {w.frames, nn::kImage, nn::kImage}, t.flow.data() + first,
            cells * sizeof(float));
  write_npy(arrays / "predicted.npy", "<f4", {w.frames, nn::kImage, nn::kImage},
            t.predicted.data() + first, cells * sizeof(float));
  return {csv_path};
}

FrameRun frame_run(const TestPart& t, const train::Checkpoint& c) {
  FrameRun r{c.experiment, c.run, {}};
  for (std::size_t i = 0; i < t.arm_share.size(); ++i)
    r.frames.push_back(FrameValues{t.begin + static_cast<std::int64_t>(i),
                                   t.episode[i],
                                   t.arm_share[i],
                                   t.arm_moving[i],
                                   {t.miw[i * 3], t.miw[i * 3 + 1], t.miw[i * 3 + 2]}});
  return r;
}

// A window scoring at least this share of the best is as clear as the best.
constexpr double kNearBest = 0.8;

// How far a window's main change sits from its middle: the first frame past half the change.
int off_centre(std::span<const double> s) {
  const double from = s.front(), to = s.back();
  const int n = static_cast<int>(s.size());
  int k = 0;
  while (k < n && std::abs(s[k] - from) <= 0.5 * std::abs(to - from)) ++k;
  return std::abs(2 * k - n);
}

}  // namespace

const char* to_string(Crossing c) { return c == Crossing::Enter ? "enter" : "leave"; }

double crossing_score(std::span<const double> share, Crossing c) {
  if (share.size() < 2) return 0;
  std::vector<double> s(share.begin(), share.end());
  if (c == Crossing::Leave) std::reverse(s.begin(), s.end());
  double falls = 0;
  for (std::size_t i = 0; i + 1 < s.size(); ++i) falls += std::max(0.0, s[i] - s[i + 1]);
  return (s.back() - s.front()) - 2 * s.front() - falls;
}

Window pick_window(std::span<const double> share, std::span<const std::int32_t> episode, int n,
                   Crossing c) {
  const auto count = static_cast<std::int64_t>(share.size());
  std::vector<std::pair<std::int64_t, double>> scored;  // windows within one episode
  double top = 0;
  for (std::int64_t f = 0; n >= 2 && f + n <= count; ++f) {
    if (episode[f] != episode[f + n - 1]) continue;  // samples of an episode are contiguous
    const double s = crossing_score(share.subspan(f, n), c);
    scored.emplace_back(f, s);
    top = std::max(top, s);
  }
  // Of the windows that score near the best, the one with the change in its middle (the
  // frames before and after it both shown), then the higher score, then the earliest.
  Window best;
  best.frames = n;
  int best_off = 0;
  for (const auto& [f, s] : scored) {
    if (top <= 0 || s < kNearBest * top) continue;
    const int off = off_centre(share.subspan(f, n));
    if (best.first >= 0 && (off > best_off || (off == best_off && s <= best.score))) continue;
    best.first = f;
    best.score = s;
    best_off = off;
  }
  return best;
}

SequenceOutcome write_sequences(const fs::path& checkpoint, const fs::path& data,
                                const fs::path& out, const SequenceOptions& opt) {
  if (opt.frames < 2) throw InputError("a sequence needs at least 2 frames");
  const train::Checkpoint c = train::read_checkpoint(checkpoint);
  const TestPart t = predict_test_part(c, checkpoint, data, opt.scaling);
  SequenceOutcome res;
  res.frames = frame_run(t, c);
  fs::create_directories(out);
  const fs::path frames_csv = out / "frames.csv";
  write_file_atomic(frames_csv, format_frames_csv({res.frames}));
  res.written.push_back(frames_csv);
  for (const Crossing kind : opt.kinds) {
    const Window w = pick_window(t.arm_share, t.episode, opt.frames, kind);
    if (w.first < 0)
      throw InputError(data.string() + ": no " + std::to_string(opt.frames) +
                       " consecutive test frames of one episode in which the hand " +
                       (kind == Crossing::Enter ? "enters" : "leaves") +
                       " the view (the input against /background/image)");
    res.windows.emplace_back(kind, w);
    const fs::path arrays = out / (std::string(to_string(kind)) + "-arrays");
    for (const fs::path& p : write_window(t, data, w, kind, out, arrays, opt.threshold))
      res.written.push_back(p);
    if (opt.figures) {
      const FigureRun f =
          run_figure_script({"--sequence", to_string(kind)}, out, opt.python, opt.figures_script);
      if (!f.note.empty()) res.figures_note = f.note;
      for (const char* ext : {".pdf", ".svg", ".png"}) {
        const fs::path p = out / (std::string(to_string(kind)) + ext);
        if (f.note.empty() && fs::exists(p)) res.written.push_back(p);
      }
    } else {
      res.figures_note = "figures not drawn (--no-figures)";
    }
    fs::remove_all(arrays);
  }
  return res;
}

}  // namespace efference::report
