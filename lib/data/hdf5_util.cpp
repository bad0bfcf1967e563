#include "data/hdf5_util.h"

#include <cstring>
#include <stdexcept>

namespace smartway::data::h5 {

void quiet() {
  static bool done = false;
  if (!done) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    done = true;
  }
}

hid_t halfType() {
  static hid_t t = [] {
    hid_t h = H5Tcopy(H5T_IEEE_F32LE);
    H5Tset_fields(h, 15, 10, 5, 0, 10);
    H5Tset_size(h, 2);
    H5Tset_ebias(h, 15);
    return h;
  }();
  return t;
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5: " + what + " failed");
}

void writeStringAttr(hid_t obj, const char* name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, value.size() + 1);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  check(H5Awrite(attr, type, value.c_str()), std::string("attribute ") + name);
}

std::string readStringAttr(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0)
    throw std::runtime_error(std::string("missing attribute '") + name + "'");
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(attr), H5Tclose);
  if (H5Tget_class(type) != H5T_STRING)
    throw std::runtime_error(std::string("attribute '") + name + "' is not a string");
  std::string out;
  if (H5Tis_variable_str(type) > 0) {
    char* s = nullptr;
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5Tget_cset(type));  // h5py writes UTF-8
    check(H5Aread(attr, mem, &s), name);
    out = s ? s : "";
    H5free_memory(s);
  } else {
    out.resize(H5Tget_size(type));
    check(H5Aread(attr, type, out.data()), name);
    out.resize(std::strlen(out.c_str()));
  }
  return out;
}

Handle createExtendible(hid_t file, const char* name, hid_t type,
                        const std::vector<hsize_t>& sample_shape, hsize_t chunk_rows) {
  std::vector<hsize_t> d{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_rows};
  for (hsize_t s : sample_shape) {
    d.push_back(s);
    maxdims.push_back(s);
    chunk.push_back(s);
  }
  Handle space(H5Screate_simple(static_cast<int>(d.size()), d.data(), maxdims.data()), H5Sclose);
  Handle props(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(props, static_cast<int>(chunk.size()), chunk.data());
  H5Pset_shuffle(props);
  H5Pset_deflate(props, 4);
  Handle ds(H5Dcreate2(file, name, type, space, H5P_DEFAULT, props, H5P_DEFAULT), H5Dclose);
  if (ds < 0) throw std::runtime_error(std::string("HDF5: cannot create dataset ") + name);
  return ds;
}

std::vector<hsize_t> dims(hid_t ds) {
  Handle space(H5Dget_space(ds), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> d(rank > 0 ? rank : 0);
  H5Sget_simple_extent_dims(space, d.data(), nullptr);
  return d;
}

namespace {
// File and memory dataspaces selecting records [at, at + rows) of `ds`.
struct RowSelection {
  Handle file_space, mem_space;
};
RowSelection selectRows(hid_t ds, hsize_t at, hsize_t rows) {
  std::vector<hsize_t> count = dims(ds), start(count.size(), 0);
  start[0] = at;
  count[0] = rows;
  RowSelection sel{Handle(H5Dget_space(ds), H5Sclose), {}};
  H5Sselect_hyperslab(sel.file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  sel.mem_space =
      Handle(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
  return sel;
}
}  // namespace

void appendRows(hid_t ds, hid_t mem, hsize_t at, hsize_t rows, const void* data) {
  std::vector<hsize_t> d = dims(ds);
  d[0] = at + rows;
  check(H5Dset_extent(ds, d.data()), "extend");
  const RowSelection sel = selectRows(ds, at, rows);
  check(H5Dwrite(ds, mem, sel.mem_space, sel.file_space, H5P_DEFAULT, data), "write");
}

bool readRows(hid_t ds, hid_t mem, hsize_t at, hsize_t rows, void* out) {
  const RowSelection sel = selectRows(ds, at, rows);
  return H5Dread(ds, mem, sel.mem_space, sel.file_space, H5P_DEFAULT, out) >= 0;
}

}  // namespace smartway::data::h5
