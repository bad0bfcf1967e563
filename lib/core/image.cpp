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
  if (mat.channels() == 1)
    cv::cvtColor(mat, rgb, cv::COLOR_GRAY2RGB);
  else if (mat.channels() == 4)
    cv::cvtColor(mat, rgb, cv::COLOR_BGRA2RGB);
  else
    cv::cvtColor(mat, rgb, cv::COLOR_BGR2RGB);
  ImageU8 out(rgb.cols, rgb.rows, 3);
  for (int y = 0; y < rgb.rows; ++y)
    std::copy(rgb.ptr<uint8_t>(y), rgb.ptr<uint8_t>(y) + rgb.cols * 3, &out.at(0, y));
  return out;
}

void writeMat(const fs::path& path, const cv::Mat& mat) {
  std::vector<uint8_t> bytes;
  if (!cv::imencode(path.extension().string(), mat, bytes))
    throw std::runtime_error("cannot encode image as " + path.extension().string());
  writeFileAtomic(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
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
  if (m.empty() || m.type() != CV_16UC1)
    throw InputError("not a 16-bit depth PNG: " + path.string());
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
  if (image.empty() || width <= 0 || height <= 0)
    throw std::logic_error("resizeImage: empty image or size");
  const int type = image.channels == 3 ? CV_8UC3 : CV_8UC1;
  const cv::Mat in(image.height, image.width, type, const_cast<uint8_t*>(image.data.data()));
  ImageU8 out(width, height, image.channels);
  cv::Mat dst(height, width, type, out.data.data());
  cv::resize(in, dst, dst.size(), 0, 0, width < image.width ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

void drawText(ImageU8& image, const std::string& text, int x, int baseline_y, double scale,
              const std::array<uint8_t, 3>& rgb) {
  if (image.channels != 3) throw std::logic_error("drawText: the image is not RGB");
  cv::Mat view(image.height, image.width, CV_8UC3, image.data.data());  // no copy
  cv::putText(view, text, {x, baseline_y}, cv::FONT_HERSHEY_SIMPLEX, scale,
              cv::Scalar(rgb[0], rgb[1], rgb[2]), 1, cv::LINE_AA);
}

int textWidth(const std::string& text, double scale) {
  int baseline = 0;
  return cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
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

namespace {
// Pillow's Resample.c, 8 bits per channel.
constexpr int kPrecisionBits = 32 - 8 - 2;

double bicubic(double x) {
  constexpr double a = -0.5;
  x = std::abs(x);
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1;
  if (x < 2.0) return (((x - 5) * x + 8) * x - 4) * a;
  return 0.0;
}

// precompute_coeffs + normalize_coeffs_8bpc: per output pixel its first input pixel, the tap
// count, and `ksize` fixed-point weights.
struct Coefficients {
  int ksize = 0;
  std::vector<int> first, count;
  std::vector<int32_t> weights;
};

Coefficients coefficients(int in_size, int out_size) {
  const double scale = static_cast<double>(in_size) / out_size;
  const double filterscale = std::max(scale, 1.0);
  const double support = 2.0 * filterscale;
  Coefficients c;
  c.ksize = static_cast<int>(std::ceil(support)) * 2 + 1;
  c.first.resize(static_cast<size_t>(out_size));
  c.count.resize(static_cast<size_t>(out_size));
  c.weights.assign(static_cast<size_t>(out_size) * c.ksize, 0);
  std::vector<double> k(static_cast<size_t>(c.ksize));
  for (int xx = 0; xx < out_size; ++xx) {
    const double center = (xx + 0.5) * scale;
    const double ss = 1.0 / filterscale;
    int xmin = static_cast<int>(center - support + 0.5);
    if (xmin < 0) xmin = 0;
    int xmax = static_cast<int>(center + support + 0.5);
    if (xmax > in_size) xmax = in_size;
    xmax -= xmin;
    double ww = 0.0;
    for (int x = 0; x < xmax; ++x) {
      const double w = bicubic((x + xmin - center + 0.5) * ss);
      k[static_cast<size_t>(x)] = w;
      ww += w;
    }
    for (int x = 0; x < c.ksize; ++x) {
      double w = x < xmax ? k[static_cast<size_t>(x)] : 0.0;
      if (x < xmax && ww != 0.0) w /= ww;
      c.weights[static_cast<size_t>(xx) * c.ksize + x] = static_cast<int32_t>(
          w < 0 ? -0.5 + w * (1 << kPrecisionBits) : 0.5 + w * (1 << kPrecisionBits));
    }
    c.first[static_cast<size_t>(xx)] = xmin;
    c.count[static_cast<size_t>(xx)] = xmax;
  }
  return c;
}

uint8_t clip8(int64_t v) {
  const int64_t shifted = v >> kPrecisionBits;  // arithmetic shift, as the C code's
  return static_cast<uint8_t>(std::clamp<int64_t>(shifted, 0, 255));
}
}  // namespace

ImageU8 resizeBicubicPillow(const ImageU8& in, int width, int height) {
  if (in.empty() || width <= 0 || height <= 0)
    throw std::invalid_argument("resizeBicubicPillow: empty image or size");
  const int ch = in.channels;
  const bool horizontal = width != in.width, vertical = height != in.height;
  const Coefficients h = coefficients(in.width, width), v = coefficients(in.height, height);
  // Only the rows the vertical pass reads go through the horizontal one.
  const int first_row = vertical ? v.first.front() : 0;
  const int last_row = vertical ? v.first.back() + v.count.back() : in.height;
  ImageU8 temp;
  const ImageU8* src = &in;
  int row_offset = 0;
  if (horizontal) {
    temp = ImageU8(width, last_row - first_row, ch);
    for (int yy = 0; yy < temp.height; ++yy)
      for (int xx = 0; xx < width; ++xx) {
        const int32_t* k = &h.weights[static_cast<size_t>(xx) * h.ksize];
        for (int c = 0; c < ch; ++c) {
          int64_t ss = 1 << (kPrecisionBits - 1);
          for (int x = 0; x < h.count[static_cast<size_t>(xx)]; ++x)
            ss += static_cast<int64_t>(
                      in.at(x + h.first[static_cast<size_t>(xx)], yy + first_row, c)) *
                  k[x];
          temp.at(xx, yy, c) = clip8(ss);
        }
      }
    src = &temp;
    row_offset = first_row;
  }
  if (!vertical) return horizontal ? temp : in;
  ImageU8 out(width, height, ch);
  for (int yy = 0; yy < height; ++yy) {
    const int32_t* k = &v.weights[static_cast<size_t>(yy) * v.ksize];
    const int y0 = v.first[static_cast<size_t>(yy)] - row_offset;
    for (int xx = 0; xx < width; ++xx)
      for (int c = 0; c < ch; ++c) {
        int64_t ss = 1 << (kPrecisionBits - 1);
        for (int y = 0; y < v.count[static_cast<size_t>(yy)]; ++y)
          ss += static_cast<int64_t>(src->at(xx, y0 + y, c)) * k[y];
        out.at(xx, yy, c) = clip8(ss);
      }
  }
  return out;
}

ImageU8 centerCrop(const ImageU8& in, int width, int height) {
  if (width > in.width || height > in.height)
    throw std::invalid_argument("centerCrop: the window is larger than the image");
  const int x0 = (in.width - width) / 2, y0 = (in.height - height) / 2;
  ImageU8 out(width, height, in.channels);
  for (int y = 0; y < height; ++y)
    std::copy_n(&in.at(x0, y0 + y), static_cast<size_t>(width) * in.channels, &out.at(0, y));
  return out;
}

}  // namespace smartway::core
