#include "generate/preview.hpp"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "data/dataset.hpp"

namespace efference::generate {
namespace {

constexpr int kS = data::kImage;

cv::Mat upscale(const cv::Mat& small, int side) {
  cv::Mat big;
  cv::resize(small, big, cv::Size(side, side), 0, 0, cv::INTER_NEAREST);
  return big;
}

cv::Mat labelled(const cv::Mat& bgr, const std::string& text) {
  cv::Mat out(bgr.rows + 18, bgr.cols, CV_8UC3, cv::Scalar(30, 30, 30));
  bgr.copyTo(out(cv::Rect(0, 18, bgr.cols, bgr.rows)));
  cv::putText(out, text, cv::Point(3, 13), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255),
              1, cv::LINE_AA);
  return out;
}

}  // namespace

std::vector<std::filesystem::path> write_preview(const std::filesystem::path& dataset,
                                                 const std::filesystem::path& dir,
                                                 std::int64_t first, std::int64_t count,
                                                 float flow_max) {
  const data::DatasetInfo info = data::read_info(dataset);
  if (first < 0 || first >= info.samples)
    throw InputError(dataset.string() + ": --first " + std::to_string(first) +
                     " is outside the dataset's " + std::to_string(info.samples) + " samples");
  count = std::min(count, info.samples - first);
  const data::Samples s = data::read_samples(dataset, first, count, true);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) throw IoError("cannot create directory " + dir.string());
  if (flow_max <= 0) {
    flow_max = 1e-6f;
    for (float v : s.flow) flow_max = std::max(flow_max, v);
  }
  const int w = s.hi_width, h = s.hi_height;
  const std::size_t px = kS * kS, hpx = static_cast<std::size_t>(w) * h;
  std::vector<std::filesystem::path> written;
  for (std::int64_t k = 0; k < count; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    cv::Mat hi(h, w, CV_8UC1, const_cast<std::uint8_t*>(&s.image_hi[uk * hpx]));
    cv::Mat img(kS, kS, CV_8UC1, const_cast<std::uint8_t*>(&s.image[uk * px]));
    cv::Mat flow(kS, kS, CV_32FC1, const_cast<float*>(&s.flow[uk * px]));
    cv::Mat flow8, heat, hi_bgr, img_bgr;
    flow.convertTo(flow8, CV_8UC1, 255.0 / flow_max);
    cv::applyColorMap(flow8, heat, cv::COLORMAP_INFERNO);
    cv::cvtColor(hi, hi_bgr, cv::COLOR_GRAY2BGR);
    cv::cvtColor(img, img_bgr, cv::COLOR_GRAY2BGR);
    // Source: static dark gray, arm blue-green, ball orange.
    cv::Mat src(kS, kS, CV_8UC3);
    const cv::Vec3b colours[3] = {{40, 40, 40}, {200, 160, 0}, {0, 140, 255}};
    for (int y = 0; y < kS; ++y)
      for (int x = 0; x < kS; ++x)
        src.at<cv::Vec3b>(y, x) = colours[s.source[uk * px + y * kS + x] % 3];

    const int i = static_cast<int>(first + k);
    char flow_label[64];
    std::snprintf(flow_label, sizeof flow_label, "flow (max %.4f)", static_cast<double>(flow_max));
    std::vector<cv::Mat> tiles = {
        labelled(hi_bgr, "frame " + std::to_string(i + 1) + " (detection)"),
        labelled(upscale(img_bgr, h), "frame " + std::to_string(i) + " 32x32"),
        labelled(upscale(heat, h), flow_label),
        labelled(upscale(src, h), "source: arm cyan, ball orange")};
    cv::Mat sheet;
    cv::hconcat(tiles, sheet);
    char name[64];
    std::snprintf(name, sizeof name, "sample_%06d.png", i);
    const std::filesystem::path path = dir / name;
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", sheet, png)) throw IoError("cannot encode " + path.string());
    write_file_atomic(path,
                      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    written.push_back(path);
  }
  return written;
}

}  // namespace efference::generate
