#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// A large file read in place instead of copied: a 200 MB checkpoint is checked and unpickled
// straight from the page cache, and each part already copied out leaves this process's memory,
// so loading it costs its tensors, not its tensors plus its bytes (README "Cost as the work grows").
// The mapping is private and read-only. This toolkit replaces files by rename (core/atomic_file.h),
// which leaves a mapped file whole; another program truncating the file while it is mapped
// would end the process with SIGBUS, as it would any program that maps files.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace smartway::core {

class MappedFile {
 public:
  /// Maps a regular file; reads a pipe or device (or an empty file) into memory instead. Throws
  /// InputError naming the path where it is missing, a folder, or cannot be read.
  explicit MappedFile(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::string_view bytes() const { return {data_, size_}; }
  /// Drops the whole pages inside [offset, offset + size) from this process's memory, for bytes
  /// already copied out; reading them again reads the file again. A no-op for a file read into
  /// memory.
  void release(uint64_t offset, size_t size) const;
  /// Whether the file is mapped (false: read into memory).
  bool mapped() const { return mapped_; }

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
  bool mapped_ = false;
  std::string read_;  // the bytes of a file that is not mapped
};

}  // namespace smartway::core
