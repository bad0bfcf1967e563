#include "data/waypoint_store.h"

#include "data/hdf5_util.h"

#include <cstring>
#include <map>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/fault.h"
#include "core/hash.h"

namespace smartway::data {
namespace fs = std::filesystem;
using core::InputError;

// ---- float16 ----------------------------------------------------------------------------------

uint16_t floatToHalf(float value) {
  uint32_t x;
  std::memcpy(&x, &value, 4);
  const uint32_t sign = (x >> 16) & 0x8000u;
  const uint32_t abs = x & 0x7FFFFFFFu;
  if (abs >= 0x7F800000u)
    return static_cast<uint16_t>(sign | (abs > 0x7F800000u ? 0x7E00u : 0x7C00u));
  if (abs >= 0x477FF000u) return static_cast<uint16_t>(sign | 0x7C00u);  // overflow -> inf
  if (abs < 0x38800000u) {  // below 2^-14: a subnormal half, or zero
    if (abs < 0x33000000u) return static_cast<uint16_t>(sign);
    const uint32_t mant = (abs & 0x007FFFFFu) | 0x00800000u;
    const int shift = 126 - static_cast<int>(abs >> 23);  // value / 2^-24 = mant >> shift
    uint32_t result = mant >> shift;
    const uint32_t rem = mant & ((1u << shift) - 1), halfway = 1u << (shift - 1);
    if (rem > halfway || (rem == halfway && (result & 1u))) ++result;
    return static_cast<uint16_t>(sign | result);
  }
  uint32_t result = ((abs - 0x38000000u) >> 13);
  const uint32_t rem = abs & 0x1FFFu;
  if (rem > 0x1000u || (rem == 0x1000u && (result & 1u))) ++result;
  return static_cast<uint16_t>(sign | result);
}

float halfToFloat(uint16_t h) {
  const uint32_t sign = (h & 0x8000u) << 16;
  uint32_t exp = (h >> 10) & 0x1Fu, mant = h & 0x3FFu, out;
  if (exp == 0) {
    if (mant == 0) {
      out = sign;
    } else {  // subnormal: normalise
      int e = -1;
      do {
        ++e;
        mant <<= 1;
      } while (!(mant & 0x400u));
      out = sign | ((127 - 15 - e) << 23) | ((mant & 0x3FFu) << 13);
    }
  } else if (exp == 31) {
    out = sign | 0x7F800000u | (mant << 13);
  } else {
    out = sign | ((exp + 127 - 15) << 23) | (mant << 13);
  }
  float f;
  std::memcpy(&f, &out, 4);
  return f;
}

// ---- HDF5 helpers -----------------------------------------------------------------------------

namespace {
using namespace h5;
constexpr size_t kIdLength = 64;
constexpr int kRows = core::PolarGrid::kRows, kCols = core::PolarGrid::kColumns;

hid_t idType() {
  static hid_t t = [] {
    hid_t s = H5Tcopy(H5T_C_S1);
    H5Tset_size(s, kIdLength);
    H5Tset_strpad(s, H5T_STR_NULLPAD);
    return s;
  }();
  return t;
}

struct DatasetSpec {
  const char* name;
  hid_t file_type, mem_type;
  std::vector<hsize_t> sample_shape;  // shape of one record (without the leading N)
};

}  // namespace

// ---- writer -----------------------------------------------------------------------------------

struct WaypointWriter::Impl {
  fs::path path, tmp;
  core::CameraRigConfig rig;
  Handle file;
  std::vector<std::pair<DatasetSpec, Handle>> sets;  // per-sample datasets
  Handle neighbours;
  std::vector<int64_t> offsets{0};
  int64_t count = 0, neighbour_count = 0;
  core::Fnv1a64 content;  // over every sample's data, in order: the content_id attribute
  bool committed = false;

  hid_t set(const char* name) const {
    for (const auto& [spec, h] : sets)
      if (std::strcmp(spec.name, name) == 0) return h;
    throw std::logic_error(name);
  }
};

WaypointWriter::WaypointWriter(const fs::path& path, const core::CameraRigConfig& rig,
                               const std::string& targets_json)
    : impl_(std::make_unique<Impl>()) {
  quiet();
  impl_->path = path;
  impl_->rig = rig;
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  impl_->tmp = path.parent_path() / ("." + path.filename().string() + ".partial");
  impl_->file =
      Handle(H5Fcreate(impl_->tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (impl_->file < 0) throw core::EnvironmentError("HDF5: cannot create " + impl_->tmp.string());
  const hsize_t v = rig.num_views;
  const std::vector<DatasetSpec> specs = {
      {"rgb",
       H5T_STD_U8LE,
       H5T_NATIVE_UINT8,
       {v, hsize_t(rig.rgb.height), hsize_t(rig.rgb.width), 3}},
      {"depth", halfType(), halfType(), {v, hsize_t(rig.depth.height), hsize_t(rig.depth.width)}},
      {"target", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {kRows, kCols}},
      {"obstacle", H5T_STD_U8LE, H5T_NATIVE_UINT8, {kRows, kCols}},
      {"occupancy", H5T_STD_U8LE, H5T_NATIVE_UINT8, {kRows, kCols}},
      {"position", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {3}},
      {"yaw", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {}},
      {"scene_id", idType(), idType(), {}},
      {"viewpoint_id", idType(), idType(), {}},
  };
  for (const auto& s : specs) {
    const bool small = s.sample_shape.size() <= 2;
    impl_->sets.emplace_back(
        s, createExtendible(impl_->file, s.name, s.file_type, s.sample_shape, small ? 32 : 1));
  }
  impl_->neighbours =
      createExtendible(impl_->file, "neighbour_positions", H5T_IEEE_F32LE, {3}, 1024);
  writeStringAttr(impl_->file, "schema", "smartway.waypoints");
  writeStringAttr(impl_->file, "camera_rig", rig.toJson());
  writeStringAttr(impl_->file, "targets", targets_json);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(
      H5Acreate2(impl_->file, "schema_version", H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose);
  const int version = kSchemaVersion;
  check(H5Awrite(attr, H5T_NATIVE_INT, &version), "schema_version");
}

WaypointWriter::~WaypointWriter() {
  if (!impl_->committed) {
    impl_->sets.clear();
    impl_->neighbours.reset();
    impl_->file.reset();
    std::error_code ec;
    fs::remove(impl_->tmp, ec);
  }
}

int64_t WaypointWriter::size() const { return impl_->count; }

void WaypointWriter::append(const WaypointSample& s) {
  const auto& rig = impl_->rig;
  if (static_cast<int>(s.rgb.size()) != rig.num_views ||
      static_cast<int>(s.depth.size()) != rig.num_views)
    throw InputError("WaypointWriter: sample has " + std::to_string(s.rgb.size()) + " RGB / " +
                     std::to_string(s.depth.size()) + " depth views, the rig has " +
                     std::to_string(rig.num_views));
  std::vector<uint8_t> rgb;
  rgb.reserve(size_t(rig.num_views) * rig.rgb.height * rig.rgb.width * 3);
  for (const auto& im : s.rgb) {
    if (im.width != rig.rgb.width || im.height != rig.rgb.height || im.channels != 3)
      throw InputError("WaypointWriter: RGB view size does not match the rig");
    rgb.insert(rgb.end(), im.data.begin(), im.data.end());
  }
  std::vector<uint16_t> depth;
  depth.reserve(size_t(rig.num_views) * rig.depth.height * rig.depth.width);
  for (const auto& im : s.depth) {
    if (im.width != rig.depth.width || im.height != rig.depth.height)
      throw InputError("WaypointWriter: depth view size does not match the rig");
    for (float z : im.data) depth.push_back(floatToHalf(z));
  }
  char scene[kIdLength] = {}, viewpoint[kIdLength] = {};
  std::strncpy(scene, s.scene_id.c_str(), kIdLength - 1);
  std::strncpy(viewpoint, s.viewpoint_id.c_str(), kIdLength - 1);
  const float pos[3] = {s.position.x, s.position.y, s.position.z};
  auto& content = impl_->content;
  content.addWords(rgb.data(), rgb.size()).addWords(depth.data(), 2 * depth.size());
  content.addWords(s.target.data(), sizeof s.target).add(s.obstacle.data(), sizeof s.obstacle);
  content.add(s.occupancy.data(), sizeof s.occupancy)
      .add(pos, sizeof pos)
      .add(&s.yaw, sizeof s.yaw);
  content.add(scene, kIdLength).add(viewpoint, kIdLength);
  const hsize_t at = impl_->count;
  appendRows(impl_->set("rgb"), H5T_NATIVE_UINT8, at, 1, rgb.data());
  appendRows(impl_->set("depth"), halfType(), at, 1, depth.data());
  appendRows(impl_->set("target"), H5T_NATIVE_FLOAT, at, 1, s.target.data());
  appendRows(impl_->set("obstacle"), H5T_NATIVE_UINT8, at, 1, s.obstacle.data());
  appendRows(impl_->set("occupancy"), H5T_NATIVE_UINT8, at, 1, s.occupancy.data());
  appendRows(impl_->set("position"), H5T_NATIVE_FLOAT, at, 1, pos);
  appendRows(impl_->set("yaw"), H5T_NATIVE_FLOAT, at, 1, &s.yaw);
  appendRows(impl_->set("scene_id"), idType(), at, 1, scene);
  appendRows(impl_->set("viewpoint_id"), idType(), at, 1, viewpoint);
  if (!s.neighbours.empty()) {
    std::vector<float> n;
    for (const auto& p : s.neighbours) n.insert(n.end(), {p.x, p.y, p.z});
    content.add(n.data(), sizeof(float) * n.size());
    appendRows(impl_->neighbours, H5T_NATIVE_FLOAT, impl_->neighbour_count, s.neighbours.size(),
               n.data());
    impl_->neighbour_count += static_cast<int64_t>(s.neighbours.size());
  }
  impl_->offsets.push_back(impl_->neighbour_count);
  content.add(&impl_->neighbour_count, sizeof impl_->neighbour_count);
  ++impl_->count;
  core::killPoint("append:" + impl_->path.filename().string());
}

void WaypointWriter::commit() {
  const hsize_t n = impl_->offsets.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle ds(H5Dcreate2(impl_->file, "neighbour_offsets", H5T_STD_I64LE, space, H5P_DEFAULT,
                       H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose);
  check(H5Dwrite(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, impl_->offsets.data()),
        "neighbour_offsets");
  ds.reset();
  writeStringAttr(impl_->file, "content_id", impl_->content.hex());
  impl_->sets.clear();
  impl_->neighbours.reset();
  check(H5Fflush(impl_->file, H5F_SCOPE_GLOBAL), "flush");
  impl_->file.reset();
  fs::rename(impl_->tmp, impl_->path);
  impl_->committed = true;
  core::killPoint("renamed:" + impl_->path.filename().string());
}

// ---- reader -----------------------------------------------------------------------------------

struct WaypointReader::Impl {
  fs::path path;
  Handle file;
  core::CameraRigConfig rig;
  std::string targets_json, content_id;
  int64_t count = 0;
  std::vector<int64_t> offsets;
  std::map<std::string, Handle> sets;
  WaypointAccess mode = WaypointAccess::kRandom;

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError("bad waypoint file " + path.string() + ": " + why);
  }

  hid_t open(const std::string& name, const std::vector<hsize_t>& sample_shape,
             bool per_sample = true) {
    if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) fail("missing dataset '" + name + "'");
    // A chunk cache that holds whole chunks: random access by sample would otherwise inflate
    // the same compressed chunk again for every sample in it. One pass in order needs only the
    // chunk it is in.
    Handle access(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
    H5Pset_chunk_cache(access, 521, mode == WaypointAccess::kSequential ? 1 << 20 : 32 << 20, 1.0);
    Handle ds(H5Dopen2(file, name.c_str(), access), H5Dclose);
    if (ds < 0) fail("cannot open dataset '" + name + "'");
    Handle space(H5Dget_space(ds), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> dims(std::max(rank, 0));
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    std::vector<hsize_t> want{per_sample     ? static_cast<hsize_t>(count)
                              : dims.empty() ? 0
                                             : dims[0]};
    want.insert(want.end(), sample_shape.begin(), sample_shape.end());
    if (dims != want) {
      std::string got, exp;
      for (auto d : dims) got += (got.empty() ? "" : ",") + std::to_string(d);
      for (auto d : want) exp += (exp.empty() ? "" : ",") + std::to_string(d);
      fail("dataset '" + name + "' has shape [" + got + "], expected [" + exp + "]");
    }
    hid_t id = ds;
    sets[name] = std::move(ds);
    return id;
  }

  void readRows(const std::string& name, hid_t mem, hsize_t at, hsize_t rows, void* out) const {
    if (!h5::readRows(sets.at(name), mem, at, rows, out))
      fail("cannot read '" + name + "' (corrupt data?)");
  }
};

WaypointReader::WaypointReader(const fs::path& path, WaypointAccess access)
    : impl_(std::make_unique<Impl>()) {
  quiet();
  impl_->path = path;
  impl_->mode = access;
  if (!fs::exists(path)) throw InputError("waypoint file not found: " + path.string());
  if (H5Fis_hdf5(path.c_str()) <= 0) impl_->fail("not an HDF5 file (truncated or corrupt?)");
  impl_->file = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (impl_->file < 0) impl_->fail("HDF5 cannot open it (corrupt?)");
  try {
    if (readStringAttr(impl_->file, "schema") != "smartway.waypoints")
      impl_->fail("schema attribute is not smartway.waypoints");
    impl_->rig = core::CameraRigConfig::fromJson(readStringAttr(impl_->file, "camera_rig"));
    impl_->targets_json = readStringAttr(impl_->file, "targets");
    if (H5Aexists(impl_->file, "content_id") > 0)
      impl_->content_id = readStringAttr(impl_->file, "content_id");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    impl_->fail(e.what());
  }
  if (H5Aexists(impl_->file, "schema_version") <= 0)
    impl_->fail("missing attribute 'schema_version'");
  {
    Handle attr(H5Aopen(impl_->file, "schema_version", H5P_DEFAULT), H5Aclose);
    int version = -1;
    if (H5Aread(attr, H5T_NATIVE_INT, &version) < 0) impl_->fail("unreadable schema_version");
    if (version != kSchemaVersion)
      impl_->fail("schema_version " + std::to_string(version) + ", this build reads " +
                  std::to_string(kSchemaVersion));
  }
  // N from the target dataset, then every dataset must agree.
  if (H5Lexists(impl_->file, "target", H5P_DEFAULT) <= 0) impl_->fail("missing dataset 'target'");
  {
    Handle ds(H5Dopen2(impl_->file, "target", H5P_DEFAULT), H5Dclose);
    Handle space(H5Dget_space(ds), H5Sclose);
    hsize_t dims[3] = {0, 0, 0};
    if (H5Sget_simple_extent_ndims(space) != 3) impl_->fail("dataset 'target' is not [N, 120, 12]");
    H5Sget_simple_extent_dims(space, dims, nullptr);
    impl_->count = static_cast<int64_t>(dims[0]);
  }
  const auto& rig = impl_->rig;
  const hsize_t v = rig.num_views;
  impl_->open("rgb", {v, hsize_t(rig.rgb.height), hsize_t(rig.rgb.width), 3});
  impl_->open("depth", {v, hsize_t(rig.depth.height), hsize_t(rig.depth.width)});
  impl_->open("target", {kRows, kCols});
  impl_->open("obstacle", {kRows, kCols});
  impl_->open("occupancy", {kRows, kCols});
  impl_->open("position", {3});
  impl_->open("yaw", {});
  impl_->open("scene_id", {});
  impl_->open("viewpoint_id", {});
  impl_->open("neighbour_positions", {3}, /*per_sample=*/false);
  {
    const hid_t ds = impl_->open("neighbour_offsets", {}, /*per_sample=*/false);
    Handle space(H5Dget_space(ds), H5Sclose);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(space, &n, nullptr);
    if (static_cast<int64_t>(n) != impl_->count + 1)
      impl_->fail("neighbour_offsets must have N + 1 entries");
    // A header can claim any extent for no storage: bound N before allocating for it.
    if (impl_->count > kMaxSamples)
      impl_->fail(std::to_string(impl_->count) + " samples is past the limit (corrupt?)");
    impl_->offsets.resize(n);
    if (H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, impl_->offsets.data()) < 0)
      impl_->fail("cannot read neighbour_offsets");
    Handle positions(H5Dget_space(impl_->sets.at("neighbour_positions")), H5Sclose);
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(positions, dims, nullptr);
    if (impl_->offsets.front() != 0 || impl_->offsets.back() != static_cast<int64_t>(dims[0]))
      impl_->fail("neighbour_offsets must run from 0 to the " + std::to_string(dims[0]) +
                  " neighbour_positions");
    for (size_t i = 1; i < n; ++i)
      if (impl_->offsets[i] < impl_->offsets[i - 1]) impl_->fail("neighbour_offsets decrease");
  }
}

WaypointReader::~WaypointReader() = default;
WaypointReader::WaypointReader(WaypointReader&&) noexcept = default;
int64_t WaypointReader::size() const { return impl_->count; }
const core::CameraRigConfig& WaypointReader::rig() const { return impl_->rig; }
const std::string& WaypointReader::targetsJson() const { return impl_->targets_json; }

const std::string& WaypointReader::contentId() const { return impl_->content_id; }

WaypointSample WaypointReader::read(int64_t i, bool with_images) const {
  if (i < 0 || i >= impl_->count)
    throw std::out_of_range("sample " + std::to_string(i) + " of " + std::to_string(impl_->count));
  WaypointSample s;
  const auto& rig = impl_->rig;
  const hsize_t at = static_cast<hsize_t>(i);
  impl_->readRows("target", H5T_NATIVE_FLOAT, at, 1, s.target.data());
  impl_->readRows("obstacle", H5T_NATIVE_UINT8, at, 1, s.obstacle.data());
  impl_->readRows("occupancy", H5T_NATIVE_UINT8, at, 1, s.occupancy.data());
  float pos[3];
  impl_->readRows("position", H5T_NATIVE_FLOAT, at, 1, pos);
  s.position = {pos[0], pos[1], pos[2]};
  impl_->readRows("yaw", H5T_NATIVE_FLOAT, at, 1, &s.yaw);
  char buf[kIdLength + 1] = {};
  impl_->readRows("scene_id", idType(), at, 1, buf);
  s.scene_id = buf;
  std::memset(buf, 0, sizeof buf);
  impl_->readRows("viewpoint_id", idType(), at, 1, buf);
  s.viewpoint_id = buf;
  const int64_t n0 = impl_->offsets[i], n1 = impl_->offsets[i + 1];
  if (n1 > n0) {
    std::vector<float> n(static_cast<size_t>(n1 - n0) * 3);
    impl_->readRows("neighbour_positions", H5T_NATIVE_FLOAT, static_cast<hsize_t>(n0),
                    static_cast<hsize_t>(n1 - n0), n.data());
    for (size_t k = 0; k < n.size(); k += 3) s.neighbours.push_back({n[k], n[k + 1], n[k + 2]});
  }
  if (with_images) {
    const size_t rgb_view = size_t(rig.rgb.height) * rig.rgb.width * 3;
    std::vector<uint8_t> rgb(rgb_view * rig.num_views);
    impl_->readRows("rgb", H5T_NATIVE_UINT8, at, 1, rgb.data());
    const size_t depth_view = size_t(rig.depth.height) * rig.depth.width;
    std::vector<uint16_t> depth(depth_view * rig.num_views);
    impl_->readRows("depth", halfType(), at, 1, depth.data());
    for (int v = 0; v < rig.num_views; ++v) {
      core::ImageU8 im(rig.rgb.width, rig.rgb.height, 3);
      std::copy(rgb.begin() + v * rgb_view, rgb.begin() + (v + 1) * rgb_view, im.data.begin());
      s.rgb.push_back(std::move(im));
      core::ImageF32 d(rig.depth.width, rig.depth.height, 1);
      for (size_t k = 0; k < depth_view; ++k) d.data[k] = halfToFloat(depth[v * depth_view + k]);
      s.depth.push_back(std::move(d));
    }
  }
  return s;
}

}  // namespace smartway::data
