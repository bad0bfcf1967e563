#include "train/feature_cache.h"

#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <cstdio>
#include <optional>

#include "core/errors.h"
#include "core/progress.h"
#include "core/hash.h"
#include "data/hdf5_util.h"
#include "data/waypoint_store.h"
#include "model/checkpoint.h"

namespace smartway::train {
namespace fs = std::filesystem;
using namespace data::h5;

namespace {
// The attributes that identify a cache file; nullopt when it cannot be read as one.
struct CacheIdentity {
  std::string encoders, hash, samples, rig, dataset_content;
};
std::optional<CacheIdentity> readIdentity(const fs::path& path) {
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (file < 0) return std::nullopt;
  try {
    // A cache of a dataset without a content_id (written before it existed) has none either.
    const std::string content =
        H5Aexists(file, "dataset_content") > 0 ? readStringAttr(file, "dataset_content") : "";
    return CacheIdentity{readStringAttr(file, "encoders"), readStringAttr(file, "weights_hash"),
                         readStringAttr(file, "samples"), readStringAttr(file, "camera_rig"),
                         content};
  } catch (const std::runtime_error&) {  // an attribute is missing: a partial or foreign file
    return std::nullopt;
  }
}
}  // namespace

fs::path ensureFeatureCache(const model::WaypointModel& model, const fs::path& dataset,
                            const fs::path& cache_dir, int batch_size) {
  quiet();
  const data::WaypointReader reader(dataset, data::WaypointAccess::kSequential);
  // The RGB input rule and int8 RGB layers change the features, so they name the cache too (bf16
  // does through the weights' hash; int8 keeps the fp32 weights beside their quantized copies).
  const bool hf = model.config().rgb_preprocess == model::RgbPreprocess::kHfDinov2 &&
                  model.config().rgb_encoder != model::RgbEncoder::kNone;
  const bool int8 = model.config().precision.rgb == model::Precision::kInt8;
  const auto& rig = reader.rig();
  const std::string encoders = std::string(model::rgbEncoderName(model.config().rgb_encoder)) +
                               (hf ? "-hf" : "") + (int8 ? "-int8" : "") + "+ddppo" +
                               (model.resizesInput(rig) ? ".resized" : "");
  const std::string hash = model::encoderWeightsHash(model);
  const fs::path path = cache_dir / (dataset.stem().string() + "." + encoders + "." + hash + ".h5");
  if (fs::exists(path)) {
    const auto id = readIdentity(path);
    // The dataset's content_id: a dataset rebuilt in place with as many samples is another one.
    if (id && id->encoders == encoders && id->hash == hash &&
        id->samples == std::to_string(reader.size()) && id->dataset_content == reader.contentId()) {
      if (core::CameraRigConfig::fromJson(id->rig) != rig)
        throw core::InputError("feature cache " + path.string() +
                               " was computed from a dataset with another camera rig (" + id->rig +
                               "); delete it or point cache_dir elsewhere");
      spdlog::info("feature cache: reusing {}", path.string());
      return path;
    }
    spdlog::warn("feature cache: {} is stale or unreadable, rebuilding", path.string());
  }
  model.checkInput(rig);
  fs::create_directories(cache_dir);
  const fs::path tmp = cache_dir / ("." + path.filename().string() + ".partial");
  {
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (file < 0) throw core::EnvironmentError("HDF5: cannot create " + tmp.string());
    const hsize_t views = reader.rig().num_views;
    Handle rgb, depth;
    core::Progress progress("feature cache " + dataset.filename().string(), reader.size(),
                            "sample");
    for (int64_t start = 0; start < reader.size(); start += batch_size) {
      const int64_t n = std::min<int64_t>(batch_size, reader.size() - start);
      std::vector<torch::Tensor> rgbs, depths;
      for (int64_t i = start; i < start + n; ++i) {
        const auto s = reader.read(i);
        const auto pano = model::panoramaTensors(s.rgb, s.depth);
        rgbs.push_back(pano.rgb[0]);
        depths.push_back(pano.depth[0]);
      }
      const auto f = model.encode(torch::stack(rgbs), torch::stack(depths));
      const auto dflat = f.depth.reshape({n, static_cast<int64_t>(views), -1}).contiguous();
      if (depth < 0)
        depth = createExtendible(file, "depth", H5T_IEEE_F32LE, {views, hsize_t(dflat.size(2))}, 1);
      appendRows(depth, H5T_NATIVE_FLOAT, start, n, dflat.data_ptr<float>());
      if (f.rgb.defined()) {
        const auto rflat = f.rgb.reshape({n, static_cast<int64_t>(views), -1}).contiguous();
        if (rgb < 0)
          rgb = createExtendible(file, "rgb", H5T_IEEE_F32LE, {views, hsize_t(rflat.size(2))}, 1);
        appendRows(rgb, H5T_NATIVE_FLOAT, start, n, rflat.data_ptr<float>());
      }
      progress.advance(n);
    }
    writeStringAttr(file, "encoders", encoders);
    writeStringAttr(file, "weights_hash", hash);
    writeStringAttr(file, "camera_rig", rig.toJson());
    writeStringAttr(file, "samples", std::to_string(reader.size()));
    writeStringAttr(file, "dataset_content", reader.contentId());
    writeStringAttr(file, "dataset", fs::absolute(dataset).string());
  }
  fs::rename(tmp, path);
  return path;
}

struct FeatureCache::Impl {
  fs::path path;
  Handle file, rgb, depth;
  int64_t count = 0;
  std::vector<hsize_t> rgb_dims, depth_dims;
};

FeatureCache::FeatureCache(const fs::path& path) : impl_(std::make_unique<Impl>()) {
  quiet();
  impl_->path = path;
  impl_->file = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (impl_->file < 0) throw core::InputError("cannot open feature cache " + path.string());
  Handle access(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
  H5Pset_chunk_cache(access, 521, 16 << 20, 1.0);
  impl_->depth = Handle(H5Dopen2(impl_->file, "depth", access), H5Dclose);
  if (impl_->depth < 0)
    throw core::InputError("feature cache " + path.string() + " has no depth features");
  impl_->depth_dims = dims(impl_->depth);
  impl_->count = static_cast<int64_t>(impl_->depth_dims[0]);
  if (H5Lexists(impl_->file, "rgb", H5P_DEFAULT) > 0) {
    impl_->rgb = Handle(H5Dopen2(impl_->file, "rgb", access), H5Dclose);
    impl_->rgb_dims = dims(impl_->rgb);
  }
}
FeatureCache::~FeatureCache() = default;
FeatureCache::FeatureCache(FeatureCache&&) noexcept = default;
int64_t FeatureCache::size() const { return impl_->count; }
bool FeatureCache::hasRgb() const { return impl_->rgb >= 0; }

model::ViewFeatures FeatureCache::read(const std::vector<int64_t>& indices,
                                       const model::PredictorOptions& o) const {
  const int64_t b = static_cast<int64_t>(indices.size());
  // The rows of `indices` as [B * V, per-view features] (the predictor flattens each view).
  auto rows = [&](const Handle& set, const std::vector<hsize_t>& d) {
    auto out = torch::empty({b, static_cast<int64_t>(d[1]), static_cast<int64_t>(d[2])});
    for (int64_t k = 0; k < b; ++k)
      if (!readRows(set, H5T_NATIVE_FLOAT, indices[k], 1, out[k].data_ptr<float>()))
        throw core::InputError("corrupt feature cache " + impl_->path.string());
    return out.reshape({b * static_cast<int64_t>(d[1]), -1});
  };
  model::ViewFeatures f;
  f.depth = rows(impl_->depth, impl_->depth_dims);
  if (o.fusion() != model::Fusion::kDepthOnly) {
    if (!hasRgb())
      throw core::InputError("feature cache " + impl_->path.string() + " has no RGB features");
    f.rgb = rows(impl_->rgb, impl_->rgb_dims);
  }
  return f;
}

}  // namespace smartway::train
