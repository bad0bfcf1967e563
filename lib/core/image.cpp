#include "core/image.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace smartway::core {
namespace fs = std::filesystem;

namespace {
cv::Mat toBgrMat(const ImageU8& image) {
  cv::Mat view(image.height, image.width, image.channels == 3 ? CV_8UC3 : CV_8UC1,
               const_cast<uint8_t*>(image.data.data()));
  if (image.channels != 3) return view.clone();
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

ImageU8 fromBgrMat(const cv::Mat& mat) {
  cv::Mat rgb;
  if (mat.channels() == 1) cv::cvtColor(mat, rgb, cv::COLOR_GRAY2RGB);
  else if (mat.channels() == 4) cv::cvtColor(mat, rgb, cv::COLOR_BGRA2RGB);
  else cv::cvtColor(mat, rgb, cv::COLOR_BGR2RGB);
  ImageU8 out(rgb.cols, rgb.rows, 3);
  for (int y = 0; y < rgb.rows; ++y)
    std::copy(rgb.ptr<uint8_t>(y), rgb.ptr<uint8_t>(y) + rgb.cols * 3, &out.at(0, y));
  return out;
}

void writeMat(const fs::path& path, const cv::Mat& mat) {
  std::vector<uint8_t> bytes;
  if (!cv::imencode(path.extension().string(), mat, bytes))
    throw std::runtime_error("cannot encode image as " + path.extension().string());
  writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}
}  // namespace

void writePng(const fs::path& path, const ImageU8& image) { writeMat(path, toBgrMat(image)); }

void writeDepthPng16(const fs::path& path, const ImageF32& depth_m) {
  cv::Mat mm(depth_m.height, depth_m.width, CV_16UC1);
  for (int y = 0; y < depth_m.height; ++y)
    for (int x = 0; x < depth_m.width; ++x) {
      const float z = depth_m.at(x, y);
      mm.at<uint16_t>(y, x) = static_cast<uint16_t>(
          std::clamp(std::isfinite(z) ? std::lround(z * 1000.0f) : 65535L, 0L, 65535L));
    }
  writeMat(path, mm);
}

ImageU8 readRgb(const fs::path& path) {
  if (!fs::exists(path)) throw InputError("image not found: " + path.string());
  const cv::Mat m = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (m.empty()) throw InputError("cannot decode image: " + path.string());
  return fromBgrMat(m);
}

ImageF32 readDepthPng16(const fs::path& path) {
  if (!fs::exists(path)) throw InputError("image not found: " + path.string());
  const cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty() || m.type() != CV_16UC1) throw InputError("not a 16-bit depth PNG: " + path.string());
  ImageF32 out(m.cols, m.rows, 1);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) out.at(x, y) = m.at<uint16_t>(y, x) / 1000.0f;
  return out;
}

ImageU8 decodeRgb(const uint8_t* bytes, size_t size) {
  const cv::Mat buf(1, static_cast<int>(size), CV_8UC1, const_cast<uint8_t*>(bytes));
  const cv::Mat m = cv::imdecode(buf, cv::IMREAD_COLOR);
  return m.empty() ? ImageU8() : fromBgrMat(m);
}

std::vector<uint8_t> encodeRgb(const ImageU8& image, const std::string& ext, int jpeg_quality) {
  std::vector<uint8_t> out;
  cv::imencode(ext, toBgrMat(image), out, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality});
  return out;
}

ImageU8 resizeImage(const ImageU8& image, int width, int height) {
  if (image.empty() || width <= 0 || height <= 0) throw std::logic_error("resizeImage: empty image or size");
  const int type = image.channels == 3 ? CV_8UC3 : CV_8UC1;
  const cv::Mat in(image.height, image.width, type, const_cast<uint8_t*>(image.data.data()));
  ImageU8 out(width, height, image.channels);
  cv::Mat dst(height, width, type, out.data.data());
  cv::resize(in, dst, dst.size(), 0, 0, width < image.width ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

ImageU8 hconcat(const std::vector<ImageU8>& images) {
  if (images.empty()) return {};
  int width = 0;
  for (const auto& im : images) {
    if (im.height != images[0].height || im.channels != images[0].channels)
      throw std::logic_error("hconcat: images differ in height or channels");
    width += im.width;
  }
  ImageU8 out(width, images[0].height, images[0].channels);
  int x0 = 0;
  for (const auto& im : images) {
    for (int y = 0; y < im.height; ++y)
      std::copy(&im.at(0, y), &im.at(0, y) + im.width * im.channels, &out.at(x0, y));
    x0 += im.width;
  }
  return out;
}

}  // namespace smartway::core
