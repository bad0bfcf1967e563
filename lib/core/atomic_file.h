#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// Atomic writes: the content goes to a temporary file in the target's folder, then a rename
// puts it in place, so a reader sees either the old file or the complete new one, never half.
#include <filesystem>
#include <cstddef>
#include <functional>
#include <string_view>

namespace smartway::core {

/// Writes `bytes` to `path` atomically, creating parent folders. Throws core::EnvironmentError (the
/// previous file, if any, is left untouched).
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);

/// Receives a streamed file's bytes in order (writeStreamAtomic).
using ByteSink = std::function<void(const void* data, size_t size)>;

/// Writes what `produce` passes to its sink to `path` atomically (fsynced before the rename, as
/// writeFileAtomic), without the whole file in memory: a 200 MB checkpoint is written as its
/// tensors stream out. `expected_bytes` (about the file's size) puts the "write:<file name>" kill
/// point (core/fault.h) where half of them are on disk, and errors name it ("failed after N of
/// <expected_bytes> bytes"), as writeFileAtomic's do.
void writeStreamAtomic(const std::filesystem::path& path, size_t expected_bytes,
                       const std::function<void(const ByteSink& sink)>& produce);

/// Calls `write(tmp)` to produce the file at a temporary path, then renames it onto `path`.
/// If `write` throws, the temporary is removed and `path` is left untouched.
void writeAtomic(const std::filesystem::path& path,
                 const std::function<void(const std::filesystem::path& tmp)>& write);

/// Reads a whole file; throws InputError naming the path when it cannot be read.
std::string readFile(const std::filesystem::path& path);

/// `name` as one safe file name (names from outside, such as episode ids, must not name another
/// folder): every character but letters, digits, '_' and '-' becomes '_'; "" becomes "_".
std::string safeFileName(const std::string& name);

}  // namespace smartway::core
