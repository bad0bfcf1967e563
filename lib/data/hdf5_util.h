#pragma once
// Layer data: navigation graphs, waypoint targets, the HDF5 dataset schema, its reader and
// builder. Never runs a network, trains or evaluates.
//
// Small RAII and IO helpers over the HDF5 C API, shared by the waypoint store and the feature
// cache. Internal to the toolkit: the public headers of data/ and train/ never show hid_t.
#include <hdf5.h>

#include <string>
#include <vector>

namespace smartway::data::h5 {

/// Owns one hid_t and closes it with the matching H5?close.
struct Handle {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  Handle() = default;
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  Handle(Handle&& o) noexcept : id(o.id), close(o.close) { o.id = -1; }
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id = o.id;
    close = o.close;
    o.id = -1;
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id >= 0 && close) close(id);
    id = -1;
  }
  operator hid_t() const { return id; }
};

/// Turns off HDF5's error printing: failures surface as return codes we turn into exceptions.
void quiet();
/// IEEE half precision (numpy / h5py float16).
hid_t halfType();
/// Throws std::runtime_error("HDF5: <what> failed") on a negative status.
void check(herr_t status, const std::string& what);
void writeStringAttr(hid_t obj, const char* name, const std::string& value);
/// Fixed or variable length (h5py) string attribute; throws std::runtime_error when absent.
std::string readStringAttr(hid_t obj, const char* name);
/// An extendible dataset [0, sample_shape...] chunked `chunk_rows` records at a time, gzip 4.
Handle createExtendible(hid_t file, const char* name, hid_t type,
                        const std::vector<hsize_t>& sample_shape, hsize_t chunk_rows);
/// Appends `rows` records at row `at` (extending the dataset).
void appendRows(hid_t dataset, hid_t mem_type, hsize_t at, hsize_t rows, const void* data);
/// Reads `rows` records from row `at`; false on an HDF5 read error (corrupt data).
bool readRows(hid_t dataset, hid_t mem_type, hsize_t at, hsize_t rows, void* out);
/// The dataset's dimensions.
std::vector<hsize_t> dims(hid_t dataset);

}  // namespace smartway::data::h5
