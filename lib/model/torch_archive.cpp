#include "model/torch_archive.h"

#include <zlib.h>

#include <caffe2/serialize/versions.h>  // constants only: no torch

#include <cstdint>
#include <cctype>
#include <map>
#include <set>
#include <string>

#include "core/errors.h"

namespace smartway::model {
namespace {

struct Bytes {
  std::string_view data;
  const std::string& what;

  [[noreturn]] void fail(const std::string& why) const { throw core::InputError(what + ": " + why); }
  uint64_t le(size_t at, int width) const {  // little-endian unsigned integer of 1, 2, 4 or 8 bytes
    if (at > data.size() || data.size() - at < size_t(width)) fail("truncated (a field at byte " + std::to_string(at) + ")");
    uint64_t v = 0;
    for (int i = width - 1; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(data[at + i]);
    return v;
  }
  bool signature(size_t at, const char* sig) const { return at <= data.size() && data.substr(at, 4) == std::string_view(sig, 4); }
};

// Walks one pickle (protocols 0-5): every length-prefixed argument must fit in what remains and
// every newline-terminated one must have its newline.
void walkPickle(const Bytes& b, const std::string& name) {
  const std::string_view p = b.data;
  auto fail = [&](size_t at, const std::string& why) { b.fail(name + ", pickle byte " + std::to_string(at) + ": " + why); };
  size_t i = 0;
  auto need = [&](size_t at, uint64_t n, const char* kind) {
    if (n > p.size() - at)
      fail(at, std::string(kind) + " claims " + std::to_string(n) + " bytes, " + std::to_string(p.size() - at) + " remain");
  };
  auto lines = [&](int count) {
    for (int k = 0; k < count; ++k) {
      const size_t nl = p.find('\n', i);
      if (nl == std::string_view::npos) fail(i, "an argument without its newline");
      i = nl + 1;
    }
  };
  while (i < p.size()) {
    const size_t at = i;
    const auto op = static_cast<uint8_t>(p[i++]);
    auto length = [&](int width) {  // reads a length prefix and skips the bytes it covers
      need(i, uint64_t(width), "a length prefix");
      const uint64_t n = b.le(i, width);
      if (width == 4 && (op == 'T' || op == 0x8b) && (n & 0x80000000u)) fail(at, "a negative length");
      i += width;
      need(i, n, "a string or number");
      i += n;
    };
    switch (op) {
      case '.': return;  // STOP
      case 0x80: case 'K': case 'q': case 'h': case 0x82: need(i, 1, "an argument"); i += 1; break;
      case 'M': case 0x83: need(i, 2, "an argument"); i += 2; break;
      case 'r': {  // LONG_BINPUT: LibTorch resizes its memo table to the index (16 bytes per slot)
        need(i, 4, "an argument");
        const uint64_t index = b.le(i, 4);
        if (index > p.size()) fail(at, "memo index " + std::to_string(index) + " in a pickle of " + std::to_string(p.size()) + " bytes");
        i += 4;
        break;
      }
      case 'J': case 'j': case 0x84: need(i, 4, "an argument"); i += 4; break;
      case 'G': need(i, 8, "a float"); i += 8; break;
      case 0x95: need(i, 8, "a frame length"); need(i + 8, b.le(i, 8), "a frame"); i += 8; break;
      case 0x8a: case 'U': case 0x8c: case 'C': length(1); break;
      case 0x8b: case 'T': case 'X': case 'B': length(4); break;
      case 0x8d: case 0x8e: case 0x96: length(8); break;
      case 'c': case 'i': lines(2); break;
      case 'I': case 'L': case 'F': case 'S': case 'V': case 'p': case 'g': case 'P': lines(1); break;
      case 'N': case 0x88: case 0x89: case '(': case '0': case '1': case '2': case ']': case ')': case '}':
      case 0x8f: case 'a': case 'e': case 'l': case 'd': case 's': case 'u': case 't': case 0x85: case 0x86:
      case 0x87: case 'R': case 'b': case 0x81: case 0x92: case 0x93: case 0x94: case 'Q': case 0x90:
      case 0x91: case 'o': case 0x97: case 0x98:
        break;
      default: return;  // not a pickle opcode: LibTorch's unpickler refuses it
    }
  }
}

}  // namespace

void checkTorchArchive(std::string_view data, const std::string& what) {
  const Bytes b{data, what};
  if (!b.signature(0, "PK\x03\x04")) b.fail("not a torch.save zip archive");
  // End of central directory: 22 bytes plus a comment of at most 64 KiB, at the end.
  if (data.size() < 22) b.fail("truncated (no zip directory)");
  size_t eocd = data.size() - 22;
  const size_t lowest = data.size() > 22 + 65535 ? data.size() - 22 - 65535 : 0;
  while (!b.signature(eocd, "PK\x05\x06")) {
    if (eocd == lowest) b.fail("truncated (no zip directory)");
    --eocd;
  }
  uint64_t entries = b.le(eocd + 10, 2), cd_offset = b.le(eocd + 16, 4);
  // A zip64 locator right before it (torch.save always writes one): LibTorch's miniz then takes
  // the entry count and directory offset from the zip64 record, so this check must too.
  if (eocd >= 20 + 56 && b.signature(eocd - 20, "PK\x06\x07")) {
    const uint64_t record = b.le(eocd - 20 + 8, 8);
    if (record <= data.size() - 56 && b.signature(record, "PK\x06\x06")) {
      entries = b.le(record + 32, 8);
      cd_offset = b.le(record + 48, 8);
    }
  }
  if (entries >= 0xFFFF || cd_offset >= 0xFFFFFFFF)
    b.fail("a zip64 archive (over 4 GiB or 65535 entries), larger than any checkpoint this toolkit writes or reads");
  if (cd_offset > eocd) b.fail("the zip directory starts past its end");
  if (entries == 0) b.fail("an empty zip archive");
  std::map<std::string, std::string_view> records;  // name -> stored bytes
  std::map<std::string, uint64_t> crcs;
  std::set<std::string> folded_names;
  std::string first;
  size_t at = cd_offset;
  for (uint64_t e = 0; e < entries; ++e) {
    if (!b.signature(at, "PK\x01\x02")) b.fail("zip directory entry " + std::to_string(e) + " is corrupt");
    const uint64_t method = b.le(at + 10, 2), packed = b.le(at + 20, 4), size = b.le(at + 24, 4);
    const uint64_t name_len = b.le(at + 28, 2), extra_len = b.le(at + 30, 2), comment_len = b.le(at + 32, 2);
    const uint64_t crc = b.le(at + 16, 4), local = b.le(at + 42, 4);
    if (at + 46 + name_len > data.size()) b.fail("truncated (a zip entry name)");
    const std::string name(data.substr(at + 46, name_len));
    if (b.le(at + 8, 2) & (1 | 32 | 64)) b.fail("zip entry '" + name + "' is encrypted");
    // miniz reads a directory entry (name ending in '/', or the DOS directory attribute) as empty
    if ((!name.empty() && name.back() == '/') || (b.le(at + 38, 4) & 0x10)) b.fail("zip entry '" + name + "' is a directory");
    const bool pickle = name.size() > 4 && name.compare(name.size() - 4, 4, ".pkl") == 0;  // data.pkl, constants.pkl
    const bool version = name.size() >= 7 && name.compare(name.size() - 7, 7, "version") == 0;
    if ((pickle || version) && (method != 0 || packed != size))
      b.fail("zip entry '" + name + "' is compressed (torch.save stores its pickles uncompressed)");
    // Other entries (TorchScript's code) may be deflated; miniz allocates the declared size, so it
    // must be one deflate can reach (at most 1032:1).
    if (method != 0 && (method != 8 || size > 1032 * packed + 1024))
      b.fail("zip entry '" + name + "' is compressed with method " + std::to_string(method) + " to " + std::to_string(packed) +
             " bytes from " + std::to_string(size));
    if (method == 0 && packed != size) b.fail("zip entry '" + name + "' is stored with two sizes");
    if (!b.signature(local, "PK\x03\x04")) b.fail("zip entry '" + name + "' has no local header");
    const uint64_t start = local + 30 + b.le(local + 26, 2) + b.le(local + 28, 2);
    if (start > cd_offset || packed > cd_offset - start)
      b.fail("zip entry '" + name + "' claims " + std::to_string(packed) + " bytes, more than the file holds");
    if (pickle) walkPickle(Bytes{data.substr(start, packed), what}, name);
    if (e == 0) first = name;
    std::string folded = name;  // LibTorch looks records up ignoring case
    for (char& c : folded) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (!folded_names.insert(folded).second) b.fail("zip entry '" + name + "' appears twice");
    records.emplace(name, data.substr(start, packed));
    crcs.emplace(name, crc);
    at += 46 + name_len + extra_len + comment_len;
  }
  // What LibTorch's reader constructor checks, checked here first: when its constructor throws,
  // the half-built reader leaks miniz's state (every bad file would leak a few hundred bytes).
  const size_t slash = first.find('/');
  if (slash == std::string::npos) b.fail("zip entry '" + first + "' is not in the archive's folder");
  const std::string folder = first.substr(0, slash + 1);
  auto version = records.find(folder + ".data/version");
  if (version == records.end()) version = records.find(folder + "version");
  if (version == records.end()) b.fail("no " + folder + "version record");
  const std::string_view text = version->second;
  const uLong crc = ::crc32(::crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(text.data()), static_cast<uInt>(text.size()));
  if (crc != crcs.at(version->first)) b.fail("zip entry '" + version->first + "' fails its CRC");
  const std::string_view digits = text.substr(0, text.find_last_not_of('\n') + 1);
  const bool numeric = !digits.empty() && digits.size() <= 4 && digits.find_first_not_of("0123456789") == std::string_view::npos;
  const uint64_t number = numeric ? std::stoull(std::string(digits)) : 0;
  if (number < caffe2::serialize::kMinSupportedFileFormatVersion || number > caffe2::serialize::kMaxSupportedFileFormatVersion)
    b.fail("file format version '" + std::string(text.substr(0, 16)) + "' (this LibTorch reads " +
           std::to_string(caffe2::serialize::kMinSupportedFileFormatVersion) + " to " +
           std::to_string(caffe2::serialize::kMaxSupportedFileFormatVersion) + ")");
}

}  // namespace smartway::model
