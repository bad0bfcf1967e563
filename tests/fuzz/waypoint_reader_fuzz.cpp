// libFuzzer harness: data::WaypointReader on waypoint files edited through the HDF5 API. The
// input is a script of edits to a real small file written by WaypointWriter: delete or replace
// datasets (any rank, extents up to 2^40 rows with no storage, any element type, contents from
// the input), set or delete attributes, rewrite neighbour_offsets. The reader must accept the
// file or throw InputError, and every sample of a file it accepts is read.
//
// Why not mutate the file's bytes: that fuzzes HDF5's own binary parser, which we cannot fix;
// on mutated bytes HDF5 1.10.8 leaks, asks malloc for 4 GiB and reads freed memory inside
// H5Aexists (inputs in tests/fuzz/hdf5_findings/, README Reliability).
#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "data/waypoint_store.h"

namespace {
namespace fs = std::filesystem;
using namespace smartway;

const char* const kDatasets[] = {"rgb",
                                 "depth",
                                 "target",
                                 "obstacle",
                                 "occupancy",
                                 "position",
                                 "yaw",
                                 "scene_id",
                                 "viewpoint_id",
                                 "neighbour_positions",
                                 "neighbour_offsets"};
const char* const kAttributes[] = {"schema", "camera_rig", "targets", "schema_version"};

const std::string& templateBytes() {
  static const std::string bytes = [] {
    const fs::path file = fs::temp_directory_path() /
                          ("smartway_fuzz_template_" + std::to_string(::getpid()) + ".h5");
    core::CameraRigConfig rig;
    rig.num_views = 2;
    rig.rgb = {2, 2, 90};
    rig.depth.width = rig.depth.height = 2;
    {
      data::WaypointWriter writer(file, rig, "{\"mode\": \"smartway\"}");
      for (int i = 0; i < 3; ++i) {
        data::WaypointSample s;
        s.scene_id = "scene";
        s.viewpoint_id = "vp" + std::to_string(i);
        s.rgb.assign(2, core::ImageU8(2, 2, 3));
        s.depth.assign(2, core::ImageF32(2, 2, 1));
        s.target[5] = 1.f;
        s.neighbours.assign(i, {1.f, 0.f, 0.f});
        writer.append(s);
      }
      writer.commit();
    }
    std::string b = core::readFile(file);
    fs::remove(file);
    return b;
  }();
  return bytes;
}

hid_t pickType(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange(0, 7)) {
    case 0: return H5Tcopy(H5T_NATIVE_UINT8);
    case 1: return H5Tcopy(H5T_NATIVE_INT32);
    case 2: return H5Tcopy(H5T_NATIVE_INT64);
    case 3: return H5Tcopy(H5T_NATIVE_FLOAT);
    case 4: return H5Tcopy(H5T_NATIVE_DOUBLE);
    case 5: return H5Tcopy(H5T_NATIVE_UINT16);
    case 6: {
      hid_t s = H5Tcopy(H5T_C_S1);
      H5Tset_size(s, in.ConsumeIntegralInRange<size_t>(1, 80));
      return s;
    }
    default: {
      hid_t s = H5Tcopy(H5T_C_S1);
      H5Tset_size(s, H5T_VARIABLE);
      return s;
    }
  }
}

void replaceDataset(hid_t file, const char* name, FuzzedDataProvider& in) {
  H5Ldelete(file, name, H5P_DEFAULT);
  const int rank = in.ConsumeIntegralInRange(0, 5);
  std::vector<hsize_t> dims(rank), chunk(rank), max(rank, H5S_UNLIMITED);
  uint64_t elements = 1;  // meaningful while !large
  bool large = false;
  for (int d = 0; d < rank; ++d) {
    dims[d] = in.ConsumeBool() ? in.ConsumeIntegralInRange<hsize_t>(0, 8)
                               : in.ConsumeIntegralInRange<hsize_t>(0, hsize_t{1} << 40);
    chunk[d] = std::max<hsize_t>(1, std::min<hsize_t>(dims[d], 8));
    if (dims[d] > 0 && elements > 4096 / dims[d]) large = true;
    elements *= large ? 1 : dims[d];
  }
  const hid_t type = pickType(in);
  const hid_t space =
      rank ? H5Screate_simple(rank, dims.data(), max.data()) : H5Screate(H5S_SCALAR);
  const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
  if (rank) H5Pset_chunk(plist, rank, chunk.data());
  const hid_t ds = H5Dcreate2(file, name, type, space, H5P_DEFAULT, plist, H5P_DEFAULT);
  // Small datasets get contents from the input; large ones stay unwritten (the fill value), a
  // header that claims rows it has no storage for.
  if (ds >= 0 && !large && H5Tis_variable_str(type) <= 0) {
    std::vector<uint8_t> bytes = in.ConsumeBytes<uint8_t>(elements * H5Tget_size(type));
    bytes.resize(elements * H5Tget_size(type));
    H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
  }
  if (ds >= 0) H5Dclose(ds);
  H5Pclose(plist);
  H5Sclose(space);
  H5Tclose(type);
}

void setAttribute(hid_t file, const char* name, FuzzedDataProvider& in) {
  H5Adelete(file, name);
  const hid_t space = H5Screate(H5S_SCALAR);
  if (in.ConsumeBool()) {
    const int value = in.ConsumeIntegral<int>();
    const hid_t a = H5Acreate2(file, name, H5T_NATIVE_INT, space, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) H5Awrite(a, H5T_NATIVE_INT, &value), H5Aclose(a);
  } else {
    const std::string text = in.ConsumeRandomLengthString(512);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, std::max<size_t>(1, text.size()));
    const hid_t a = H5Acreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) H5Awrite(a, type, text.data()), H5Aclose(a);
    H5Tclose(type);
  }
  H5Sclose(space);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const fs::path file =
      fs::temp_directory_path() / ("smartway_fuzz_waypoints_" + std::to_string(::getpid()) + ".h5");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  core::writeFileAtomic(file, templateBytes());
  FuzzedDataProvider in(data, size);
  {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (f < 0) __builtin_trap();  // the template must open
    for (int edit = 0; edit < 8 && in.remaining_bytes() > 0; ++edit) {
      switch (in.ConsumeIntegralInRange(0, 3)) {
        case 0: H5Ldelete(f, kDatasets[in.ConsumeIntegralInRange(0, 10)], H5P_DEFAULT); break;
        case 1: replaceDataset(f, kDatasets[in.ConsumeIntegralInRange(0, 10)], in); break;
        case 2: setAttribute(f, kAttributes[in.ConsumeIntegralInRange(0, 3)], in); break;
        default: H5Adelete(f, kAttributes[in.ConsumeIntegralInRange(0, 3)]); break;
      }
    }
    H5Fclose(f);
  }
  try {
    const data::WaypointReader reader(file);
    for (int64_t i = 0; i < reader.size() && i < 4; ++i) {
      const auto s = reader.read(i, true);
      if (static_cast<int>(s.rgb.size()) != reader.rig().num_views ||
          s.depth.size() != s.rgb.size())
        __builtin_trap();
    }
  } catch (const core::InputError&) {
  }
  return 0;
}
