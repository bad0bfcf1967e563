#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/errors.h"
#include "core/fault.h"

namespace smartway::core {
namespace fs = std::filesystem;

namespace {
fs::path temporarySibling(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  return path.parent_path() / ("." + path.filename().string() + ".tmp." +
                               std::to_string(::getpid()) + "." + std::to_string(counter++));
}
}  // namespace

void writeAtomic(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  const fs::path tmp = temporarySibling(path);
  try {
    write(tmp);
    if (!fs::exists(tmp)) throw std::runtime_error("writer produced no file");
    fs::rename(tmp, path);
    killPoint("renamed:" + path.filename().string());
  } catch (const std::exception& e) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw EnvironmentError("cannot write " + path.string() + ": " + e.what());
  }
}

void writeStreamAtomic(const fs::path& path, size_t expected_bytes,
                       const std::function<void(const ByteSink&)>& produce) {
  writeAtomic(path, [&](const fs::path& tmp) {
    // POSIX calls rather than a stream: the error says why (ENOSPC, EFBIG, EDQUOT), and fsync
    // puts the bytes on disk before the rename makes them the file (a power cut then leaves the
    // old file or the new one, not an empty one).
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
      throw EnvironmentError("cannot create " + tmp.string() + ": " + std::strerror(errno));
    const std::string kill_point = "write:" + path.filename().string();
    const size_t half = (expected_bytes + 1) / 2;
    size_t done = 0;
    const ByteSink sink = [&](const void* data, size_t size) {
      const char* bytes = static_cast<const char*>(data);
      for (size_t written = 0; written < size;) {
        const ssize_t n = ::write(fd, bytes + written, size - written);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
          const int err = errno;
          throw EnvironmentError("write to " + tmp.string() + " failed after " +
                                 std::to_string(done + written) + " of " +
                                 std::to_string(std::max(expected_bytes, done + size)) +
                                 " bytes: " + std::strerror(err));
        }
        written += static_cast<size_t>(n);
      }
      const bool crossed_half = done < half && done + size >= half;
      done += size;
      if (crossed_half) killPoint(kill_point);
    };
    try {
      produce(sink);
    } catch (...) {
      ::close(fd);
      throw;
    }
    const int synced = ::fsync(fd) == 0 ? 0 : errno;
    const int closed = ::close(fd) == 0 ? 0 : errno;
    if (synced || closed)
      throw EnvironmentError("cannot flush " + tmp.string() + ": " +
                             std::strerror(synced ? synced : closed));
  });
}

void writeFileAtomic(const fs::path& path, std::string_view bytes) {
  // Two halves, so a kill test can stop the process with half the bytes on disk.
  const size_t half = (bytes.size() + 1) / 2;
  writeStreamAtomic(path, bytes.size(), [&](const ByteSink& sink) {
    sink(bytes.data(), half);
    sink(bytes.data() + half, bytes.size() - half);
  });
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open file: " + path.string());
  // Into a string of the file's size: a stringstream's str() would copy it once more, and a
  // checkpoint would be held twice while it loads.
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError("is a folder, not a file: " + path.string());
  if (fs::is_regular_file(path, ec)) {
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    in.seekg(0);
    std::string bytes(static_cast<size_t>(std::max<std::streamoff>(size, 0)), '\0');
    if (size < 0 || !in.read(bytes.data(), size))
      throw InputError("cannot read file: " + path.string());
    return bytes;
  }
  std::ostringstream ss;  // a pipe or device: as it comes
  ss << in.rdbuf();
  return ss.str();
}

std::string safeFileName(const std::string& name) {
  std::string out = name;
  for (auto& ch : out)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '-') ch = '_';
  return out.empty() ? "_" : out;
}

}  // namespace smartway::core
