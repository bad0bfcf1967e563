#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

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

void writeFileAtomic(const fs::path& path, std::string_view bytes) {
  writeAtomic(path, [&](const fs::path& tmp) {
    // POSIX calls rather than a stream: the error says why (ENOSPC, EFBIG, EDQUOT), and fsync
    // puts the bytes on disk before the rename makes them the file (a power cut then leaves the
    // old file or the new one, not an empty one).
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
      throw EnvironmentError("cannot create " + tmp.string() + ": " + std::strerror(errno));
    const std::string kill_point = "write:" + path.filename().string();
    size_t done = 0;
    bool halfway = false;
    while (done < bytes.size()) {
      // Two halves, so a kill test can stop the process with half the bytes on disk.
      const size_t chunk = !halfway ? (bytes.size() + 1) / 2 - done : bytes.size() - done;
      const ssize_t n = ::write(fd, bytes.data() + done, chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        const int err = errno;
        ::close(fd);
        throw EnvironmentError("write to " + tmp.string() + " failed after " +
                               std::to_string(done) + " of " + std::to_string(bytes.size()) +
                               " bytes: " + std::strerror(err));
      }
      done += static_cast<size_t>(n);
      if (!halfway && done >= (bytes.size() + 1) / 2) {
        halfway = true;
        killPoint(kill_point);
      }
    }
    const int synced = ::fsync(fd) == 0 ? 0 : errno;
    const int closed = ::close(fd) == 0 ? 0 : errno;
    if (synced || closed)
      throw EnvironmentError("cannot flush " + tmp.string() + ": " +
                             std::strerror(synced ? synced : closed));
  });
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open file: " + path.string());
  std::ostringstream ss;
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
