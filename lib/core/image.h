#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// Plain images owned by the toolkit (row-major, interleaved channels) and their file IO.
// OpenCV stays in image.cpp; the buffers wrap into torch tensors or cv::Mat without copies.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace smartway::core {

template <typename T>
struct Image {
  int width = 0, height = 0, channels = 1;
  std::vector<T> data;

  Image() = default;
  Image(int w, int h, int c, T fill = T{})
      : width(w), height(h), channels(c), data(static_cast<size_t>(w) * h * c, fill) {}
  T& at(int x, int y, int c = 0) {
    return data[(static_cast<size_t>(y) * width + x) * channels + c];
  }
  const T& at(int x, int y, int c = 0) const {
    return data[(static_cast<size_t>(y) * width + x) * channels + c];
  }
  bool empty() const { return data.empty(); }
};

using ImageU8 = Image<uint8_t>;   ///< RGB (3 channels) or grey
using ImageF32 = Image<float>;    ///< depth, 1 channel
using ImageI32 = Image<int32_t>;  ///< semantic ids, 1 channel

/// Writes an 8-bit RGB or grey PNG (atomically). RGB data is in RGB order.
void writePng(const std::filesystem::path& path, const ImageU8& image);
/// Writes depth in metres as a 16-bit PNG of millimetres (clipped to 65.535 m).
void writeDepthPng16(const std::filesystem::path& path, const ImageF32& depth_m);
/// Reads a PNG/JPEG as 8-bit RGB. InputError when missing or undecodable.
ImageU8 readRgb(const std::filesystem::path& path);
/// Reads a 16-bit millimetre depth PNG back to metres.
ImageF32 readDepthPng16(const std::filesystem::path& path);
/// Decodes an encoded image (PNG, JPEG) from memory into RGB; empty image on failure.
ImageU8 decodeRgb(const uint8_t* bytes, size_t size);
/// Encodes RGB as PNG or JPEG (`ext` ".png" / ".jpg") into memory.
std::vector<uint8_t> encodeRgb(const ImageU8& image, const std::string& ext, int jpeg_quality = 90);
/// Resizes with area averaging (shrinking) or bilinear interpolation (growing).
ImageU8 resizeImage(const ImageU8& image, int width, int height);
/// Resizes as Pillow's Image.resize(..., BICUBIC) does for 8-bit images (Resample.c: the a = -0.5
/// cubic widened by the scale when shrinking, 22-bit fixed-point weights, the horizontal pass
/// rounded to 8 bits before the vertical one), so Hugging Face image processors' inputs match.
ImageU8 resizeBicubicPillow(const ImageU8& image, int width, int height);
/// The centre `width` x `height` window (top-left at ((W - w) / 2, (H - h) / 2), integer division).
ImageU8 centerCrop(const ImageU8& image, int width, int height);
/// Places images side by side (same height and channels).
ImageU8 hconcat(const std::vector<ImageU8>& images);
/// Writes `text` on a 3-channel image in `rgb`, its baseline at row `baseline_y` from column `x`
/// (OpenCV's Hershey simplex font, anti-aliased; `scale` 0.45 is about 10 px tall), clipped to
/// the image.
void drawText(ImageU8& image, const std::string& text, int x, int baseline_y, double scale,
              const std::array<uint8_t, 3>& rgb);
/// The width in pixels drawText (and the plots' and maps' OpenCV labels, the same font at
/// thickness 1) gives `text` at `scale`.
int textWidth(const std::string& text, double scale);

}  // namespace smartway::core
