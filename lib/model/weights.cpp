#include "model/weights.h"

#include <torch/torch.h>

#include <caffe2/serialize/inline_container.h>
#include <torch/csrc/jit/serialization/export.h>
#include <torch/csrc/jit/serialization/pickler.h>
#include <torch/csrc/jit/serialization/storage_context.h>
#include <torch/csrc/jit/serialization/unpickler.h>

#include <zlib.h>

#include <atomic>
#include <cstring>
#include <exception>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/mapped_file.h"
#include "model/torch_archive.h"

namespace smartway::model {
namespace fs = std::filesystem;
using core::InputError;

const std::vector<std::string>& smartwayUnusedKeys() {
  static const std::vector<std::string> keys = {"visual_fc_rgb.0.weight", "visual_fc_rgb.0.bias",
                                                "visual_merge.0.weight",  "visual_merge.0.bias",
                                                "attn.in_proj_weight",    "attn.in_proj_bias",
                                                "attn.out_proj.weight",   "attn.out_proj.bias",
                                                "ffn.0.weight",           "ffn.0.bias",
                                                "ffn.3.weight",           "ffn.3.bias"};
  return keys;
}

namespace {
// The bytes each storage's record holds, by the storage's data pointer (LibTorch sizes a storage
// by the element count the pickle claims, not by the record it reads: a 16-byte record can back
// a storage said to hold 10^6 bytes, found by the checkpoint fuzzer).
using RecordBytes = std::unordered_map<const void*, size_t>;

// Calls `visit` on every tensor inside `root` (dicts, lists and tuples, nested at most 64 deep).
template <typename Visit>
void forEachTensor(const c10::IValue& root, const std::string& what, const Visit& visit) {
  std::vector<std::pair<c10::IValue, int>> todo{{root, 0}};  // (value, nesting depth)
  while (!todo.empty()) {
    const auto [v, depth] = todo.back();
    todo.pop_back();
    if (depth > 64) throw InputError(what + ": values nested more than 64 deep");
    if (v.isGenericDict()) {
      for (const auto& item : v.toGenericDict()) {
        todo.emplace_back(item.key(), depth + 1);
        todo.emplace_back(item.value(), depth + 1);
      }
    } else if (v.isList()) {
      for (const auto& item : v.toListRef()) todo.emplace_back(item, depth + 1);
    } else if (v.isTuple()) {
      for (const auto& item : v.toTupleRef().elements()) todo.emplace_back(item, depth + 1);
    } else if (v.isTensor()) {
      visit(v.toTensor());
    }
  }
}

// LibTorch 1.13 rebuilds a pickled tensor with whatever sizes, strides and offset the file says,
// over whatever storage the file says: a 1-byte storage can carry a [10^6] view, and reading it
// reads past the buffer (found by the checkpoint fuzzer). So every storage must be backed by
// its record and every tensor must lie inside its storage.
void checkTensorsInsideStorage(const c10::IValue& root, const RecordBytes& records,
                               const std::string& what) {
  forEachTensor(root, what, [&](const at::Tensor& t) {
    if (t.layout() != torch::kStrided || !t.has_storage())
      throw InputError(what + ": a tensor that is not dense");
    const auto record = records.find(t.storage().data());
    const size_t backed = record == records.end() ? 0 : record->second;
    if (t.storage().nbytes() > backed)
      throw InputError(what + ": a storage said to hold " + std::to_string(t.storage().nbytes()) +
                       " bytes, its record holds " + std::to_string(backed));
    if (t.numel() == 0) return;
    // One past the highest element the view touches, in elements (128-bit: no product of two
    // int64 overflows, and the sum stops growing once it exceeds the storage).
    using Wide = unsigned __int128;
    const Wide capacity = t.storage().nbytes() / t.element_size();
    bool valid = t.storage_offset() >= 0;
    Wide end = valid ? Wide(t.storage_offset()) + 1 : 0;
    for (int64_t d = 0; d < t.dim() && valid; ++d) {
      valid = t.stride(d) >= 0 && t.size(d) > 0;
      if (valid) end += Wide(t.size(d) - 1) * Wide(t.stride(d));
      valid = valid && end <= capacity;
    }
    if (!valid || end > capacity)
      throw InputError(what + ": a tensor of shape " + c10::str(t.sizes()) +
                       " does not fit in its storage of " + std::to_string(t.storage().nbytes()) +
                       " bytes");
  });
}

// Copies the first `n` bytes of `from`, which lies at `offset` in the file, to `to` in 4 MiB
// slices, each dropped from memory once read (for a mapped file), so that a large record is never
// in memory twice, here and in its tensor. Where `crc` is given, the CRC-32 of all of `from` is
// added to it.
void copyOut(std::string_view from, size_t n, char* to, size_t offset,
             const core::MappedFile* mapping, uLong* crc) {
  constexpr size_t kSlice = 4u << 20;
  for (size_t done = 0; done < from.size(); done += kSlice) {
    const size_t part = std::min(kSlice, from.size() - done);
    if (done < n) std::memcpy(to + done, from.data() + done, std::min(part, n - done));
    if (crc)
      *crc = ::crc32(*crc, reinterpret_cast<const Bytef*>(from.data() + done),
                     static_cast<uInt>(part));
    if (mapping) mapping->release(offset + done, part);
  }
}

// The file's bytes as LibTorch's zip reader sees them, without a copy; each part read is copied
// out by copyOut.
class BytesReadAdapter final : public caffe2::serialize::ReadAdapterInterface {
 public:
  BytesReadAdapter(std::string_view bytes, const core::MappedFile* mapping)
      : bytes_(bytes), mapping_(mapping) {}
  size_t size() const override { return bytes_.size(); }
  size_t read(uint64_t pos, void* buf, size_t n, const char* /*what*/) const override {
    if (pos >= bytes_.size()) return 0;
    n = std::min<size_t>(n, bytes_.size() - pos);
    copyOut(bytes_.substr(pos, n), n, static_cast<char*>(buf), pos, mapping_, nullptr);
    return n;
  }

 private:
  std::string_view bytes_;
  const core::MappedFile* mapping_;
};

// Storages that point into the file's bytes while the pickle is parsed, by data pointer.
using BorrowedRecords = std::unordered_map<const void*, const ArchiveRecord*>;

// A borrowed record's DataPtr counts itself out, so that no tensor can outlive the bytes it reads.
void returnBorrowedRecord(void* count) { --*static_cast<std::atomic<int64_t>*>(count); }

// Gives every tensor still reading the file's bytes a storage of its own: its record copied out
// (copyOut) and checked against its zip CRC where the file records one, which neither LibTorch's
// reader nor Python's torch.load checks. Tensors that shared a storage still share one.
void copyBorrowedRecords(const c10::IValue& root, const BorrowedRecords& borrowed,
                         std::string_view bytes, const core::MappedFile* mapping,
                         const std::string& what) {
  // By storage, not by record: two zip entries may name the same bytes with different sizes.
  std::unordered_map<const c10::StorageImpl*, c10::Storage> copies;
  forEachTensor(root, what, [&](const at::Tensor& t) {
    const auto record = borrowed.find(t.storage().data());
    if (record == borrowed.end()) return;
    auto [copy, first] = copies.try_emplace(t.storage().unsafeGetStorageImpl());
    if (first) {
      const std::string_view from = record->second->bytes;
      const size_t offset = static_cast<size_t>(from.data() - bytes.data());
      const size_t n = t.storage().nbytes();  // at most the record (checkTensorsInsideStorage)
      copy->second = c10::Storage(c10::Storage::use_byte_size_t(), n, at::getCPUAllocator(),
                                  /*resizable=*/false);
      uLong crc = ::crc32(0L, Z_NULL, 0);
      copyOut(from, n, static_cast<char*>(copy->second.data()), offset, mapping, &crc);
      if (!record->second->crcMatches(crc))
        throw InputError(what + ": the tensor record at byte " + std::to_string(offset) + " (" +
                         std::to_string(from.size()) +
                         " bytes) fails its CRC: the file is corrupt");
    }
    t.unsafeGetTensorImpl()->set_storage_keep_dtype(copy->second);
  });
}

// What torch::pickle_load does (LibTorch's readArchiveAndTensors), with these changes: each
// storage record is read once however many tensors name it (as Python's torch.load does; LibTorch
// reads it again per tensor, so a small file could ask for any multiple of itself); a stored
// record is read in place while the pickle is parsed, and copied out only if its tensor is kept
// (values of the top-level dict's `unread` keys become None, their records never read); each
// record copied is checked against its CRC.
c10::IValue unpickleArchive(std::string_view bytes, const std::string& what,
                            const core::MappedFile* mapping,
                            const std::vector<std::string>& unread) {
  // LibTorch's reader would allocate whatever the file claims
  const ArchiveRecords archive = checkTorchArchive(bytes, what);
  if (mapping) mapping->release(0, bytes.size());  // the directory and pickles the check read
  std::atomic<int64_t> borrowed_count{0};  // before `value`: outlives every borrowed DataPtr
  BorrowedRecords borrowed;
  RecordBytes records;
  c10::IValue value;
  try {
    caffe2::serialize::PyTorchStreamReader reader(
        std::make_shared<BytesReadAdapter>(bytes, mapping));
    const auto [pickle, pickle_size] = reader.getRecord("data.pkl");
    size_t consumed = 0;
    auto read = [&, data = static_cast<const char*>(pickle.get()), size = pickle_size](char* out,
                                                                                       size_t n) {
      n = std::min(n, size - consumed);
      std::memcpy(out, data + consumed, n);
      consumed += n;
      return n;
    };
    auto readRecord = [&](const std::string& key) {
      const std::string name = "data/" + key;
      const auto in_file = archive.find(reader.getRecordOffset(name));
      if (in_file != archive.end() && in_file->second.stored) {
        void* data = const_cast<char*>(in_file->second.bytes.data());
        records[data] = in_file->second.bytes.size();
        borrowed[data] = &in_file->second;
        ++borrowed_count;
        return at::DataPtr(data, &borrowed_count, &returnBorrowedRecord, at::kCPU);
      }
      auto [data, size] = reader.getRecord(name);  // compressed by another zip tool: inflated
      records[data.get()] = size;
      return std::move(data);
    };
    torch::jit::Unpickler unpickler(read, nullptr, nullptr, readRecord, c10::nullopt,
                                    /*use_storage_device=*/false,
                                    torch::jit::Unpickler::defaultTypeParser,
                                    std::make_shared<torch::jit::DeserializationStorageContext>());
    unpickler.set_version(reader.version());
    value = unpickler.parse_ivalue();
  } catch (const std::exception& e) {
    throw InputError(what + ": " + std::string(e.what()).substr(0, 300));
  }
  checkTensorsInsideStorage(value, records, what);
  if (value.isGenericDict()) {
    auto dict = value.toGenericDict();
    for (const auto& key : unread)
      if (dict.contains(key)) dict.insert_or_assign(key, c10::IValue());
  }
  copyBorrowedRecords(value, borrowed, bytes, mapping, what);
  if (borrowed_count != 0) {  // a tensor somewhere forEachTensor does not look
    value = c10::IValue();
    throw InputError(what + ": a tensor inside a value that is not a dict, list or tuple");
  }
  return value;
}
}  // namespace

c10::IValue unpickle(std::string_view bytes, const std::string& what) {
  return unpickleArchive(bytes, what, nullptr, {});
}

c10::IValue unpickleFile(const fs::path& path, const std::string& what,
                         const std::vector<std::string>& unread) {
  const core::MappedFile file(path);
  return unpickleArchive(file.bytes(), what, &file, unread);
}

namespace {
std::string tensorDictError(const std::string& source) {
  return "cannot read weights " + source + " (expected torch.save({name: tensor}))";
}

std::map<std::string, torch::Tensor> tensorDictOf(const c10::IValue& value,
                                                  const std::string& source) {
  try {
    return tensorMapOf(value, "weights " + source);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + "; convert with scripts/export_weights.py");
  }
}
}  // namespace

std::map<std::string, torch::Tensor> readTensorDict(const fs::path& path) {
  if (!fs::exists(path)) throw InputError("weights file not found: " + path.string());
  return tensorDictOf(unpickleFile(path, tensorDictError(path.string())), path.string());
}

std::map<std::string, torch::Tensor> tensorMapOf(const c10::IValue& value,
                                                 const std::string& what) {
  if (!value.isGenericDict()) throw InputError(what + " are not a {name: tensor} dict");
  std::map<std::string, torch::Tensor> out;
  for (const auto& item : value.toGenericDict()) {
    if (!item.key().isString() || !item.value().isTensor())
      throw InputError(what + " hold a non-tensor entry");
    out[item.key().toStringRef()] = item.value().toTensor();
  }
  return out;
}

std::map<std::string, torch::Tensor> parseTensorDict(const std::string& bytes,
                                                     const std::string& source) {
  return tensorDictOf(unpickle(bytes, tensorDictError(source)), source);
}

void writeTorchFile(const fs::path& path, const c10::IValue& value) {
  // torch::pickle_save's steps (LibTorch 1.13, torch/csrc/jit/serialization/pickle.cpp): the
  // pickle with tensors as persistent ids, then a zip archive of it and of every tensor's storage;
  // here the archive goes to the file as it is made.
  std::vector<char> pickle;
  torch::jit::Pickler pickler(
      [&](const char* data, size_t size) { pickle.insert(pickle.end(), data, data + size); });
  pickler.protocol();
  pickler.pushIValue(value);
  pickler.stop();
  size_t expected = pickle.size();
  for (const auto& t : pickler.tensorData()) expected += t.storage().nbytes();
  core::writeStreamAtomic(path, expected, [&](const core::ByteSink& sink) {
    // A failed write is kept and rethrown once the archive is done: an exception must not cross
    // miniz's C frames, and a short write would make the archive throw from its destructor.
    std::exception_ptr failed;
    {
      caffe2::serialize::PyTorchStreamWriter archive([&](const void* data, size_t size) {
        if (failed) return size;
        try {
          sink(data, size);
        } catch (...) {
          failed = std::current_exception();
        }
        return size;
      });
      torch::jit::writeArchiveAndTensors("data", pickle.data(), pickle.size(), pickler.tensorData(),
                                         archive);
      archive.writeEndOfFile();
    }
    if (failed) std::rethrow_exception(failed);
  });
}

void writeTensorDict(const fs::path& path, const std::map<std::string, torch::Tensor>& tensors) {
  c10::Dict<std::string, torch::Tensor> dict;
  for (const auto& [k, v] : tensors) dict.insert(k, v.detach().cpu().contiguous());
  writeTorchFile(path, torch::IValue(dict));
}

std::map<std::string, torch::Tensor> stateDict(const torch::nn::Module& module) {
  std::map<std::string, torch::Tensor> out;
  for (const auto& p : module.named_parameters()) out[p.key()] = p.value();
  for (const auto& b : module.named_buffers()) out[b.key()] = b.value();
  return out;
}

namespace {
bool isIgnored(const std::string& key, const std::vector<std::string>& ignored) {
  for (const auto& pattern : ignored) {
    if (key == pattern) return true;
    if (!pattern.empty() && pattern.back() == '.' && key.compare(0, pattern.size(), pattern) == 0)
      return true;
  }
  return false;
}

std::string list(const std::vector<std::string>& names, size_t max = 12) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < max; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > max) s += ", ... (" + std::to_string(names.size()) + " in all)";
  return s;
}
}  // namespace

LoadReport loadStateDict(torch::nn::Module& module,
                         const std::map<std::string, torch::Tensor>& file,
                         const LoadOptions& options) {
  std::map<std::string, torch::Tensor> tensors;
  for (const auto& [k, v] : file) {
    std::string key = k;
    if (!options.strip_prefix.empty() &&
        key.compare(0, options.strip_prefix.size(), options.strip_prefix) == 0)
      key = key.substr(options.strip_prefix.size());
    tensors[key] = v;
  }
  auto targets = stateDict(module);
  LoadReport report;
  std::vector<std::string> missing, unexpected, mismatched;
  for (const auto& [name, target] : targets) {
    auto it = tensors.find(name);
    if (it == tensors.end()) {
      missing.push_back(name);
    } else if (it->second.sizes() != target.sizes()) {
      std::ostringstream s;
      s << name << " (file " << it->second.sizes() << ", model " << target.sizes() << ")";
      mismatched.push_back(s.str());
    }
  }
  for (const auto& [name, t] : tensors) {
    if (targets.count(name)) continue;
    if (isIgnored(name, options.ignored))
      report.ignored.push_back(name);
    else
      unexpected.push_back(name);
  }
  if (!missing.empty() || !unexpected.empty() || !mismatched.empty()) {
    std::string msg = "weights do not fit the model:";
    if (!missing.empty()) msg += "\n  missing keys: " + list(missing);
    if (!unexpected.empty()) msg += "\n  unexpected keys: " + list(unexpected);
    if (!mismatched.empty()) msg += "\n  shape mismatches: " + list(mismatched);
    throw InputError(msg);
  }
  torch::NoGradGuard no_grad;
  for (auto& [name, target] : targets) {
    target.copy_(tensors.at(name).to(target.dtype()));
    ++report.loaded;
  }
  return report;
}

LoadReport loadStateDict(torch::nn::Module& module, const fs::path& path,
                         const LoadOptions& options) {
  try {
    return loadStateDict(module, readTensorDict(path), options);
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.find(path.string()) != std::string::npos) throw;
    throw InputError(path.string() + ": " + what);
  }
}

}  // namespace smartway::model
