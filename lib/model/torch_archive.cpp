#include "model/torch_archive.h"

#include <zlib.h>

#include <caffe2/serialize/versions.h>  // constants only: no torch

#include <cctype>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/errors.h"

namespace smartway::model {
namespace {

struct Bytes {
  std::string_view data;
  const std::string& what;

  [[noreturn]] void fail(const std::string& why) const {
    throw core::InputError(what + ": " + why);
  }
  uint64_t le(size_t at, int width) const {  // little-endian unsigned integer of 1, 2, 4 or 8 bytes
    if (at > data.size() || data.size() - at < size_t(width))
      fail("truncated (a field at byte " + std::to_string(at) + ")");
    uint64_t v = 0;
    for (int i = width - 1; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(data[at + i]);
    return v;
  }
  bool signature(size_t at, const char* sig) const {
    return at <= data.size() && data.substr(at, 4) == std::string_view(sig, 4);
  }
};

// Walks one pickle (protocols 0-5) the way pickletools does, without building values: every
// length-prefixed argument fits in what remains, every newline-terminated one has its newline,
// every opcode finds the items it pops (above the topmost mark, and a mark where it needs one),
// dicts are built from (key, value) pairs, every memo get names a slot put before, and STOP
// leaves exactly one value. LibTorch 1.13's unpickler checks none of the stack: a TUPLE2 on a
// one-item stack freed a wild pointer, an odd SETITEMS read a value from past the stack's end.
// Long by design (over 80 lines): an opcode interpreter, one case per pickle opcode.
void walkPickle(const Bytes& b, const std::string& name) {
  const std::string_view p = b.data;
  auto fail = [&](size_t at, const std::string& why) {
    b.fail(name + ", pickle byte " + std::to_string(at) + ": " + why);
  };
  size_t i = 0;
  auto need = [&](size_t at, uint64_t n, const char* kind) {
    if (n > p.size() - at)
      fail(at, std::string(kind) + " claims " + std::to_string(n) + " bytes, " +
                   std::to_string(p.size() - at) + " remain");
  };
  auto line = [&]() {  // a newline-terminated argument
    const size_t nl = p.find('\n', i);
    if (nl == std::string_view::npos) fail(i, "an argument without its newline");
    const std::string_view text = p.substr(i, nl - i);
    i = nl + 1;
    return text;
  };
  // The stack as counts: items above each mark (marks.size() + 1 groups; the last is the top).
  std::vector<uint64_t> groups{0};
  std::set<uint64_t> memo;
  while (i < p.size()) {
    const size_t at = i;
    const auto op = static_cast<uint8_t>(p[i++]);
    auto length = [&](int width) {  // reads a length prefix and skips the bytes it covers
      need(i, uint64_t(width), "a length prefix");
      const uint64_t n = b.le(i, width);
      if (width == 4 && (op == 'T' || op == 0x8b) && (n & 0x80000000u))
        fail(at, "a negative length");
      i += width;
      need(i, n, "a string or number");
      i += n;
    };
    auto fixed = [&](size_t n) {  // an argument of n bytes; returns it little-endian (n <= 8)
      need(i, n, "an argument");
      const uint64_t v = b.le(i, int(n));
      i += n;
      return v;
    };
    auto pops = [&](uint64_t n, uint64_t pushes) {
      if (groups.back() < n)
        fail(at, "opcode 0x" + std::string(1, "0123456789abcdef"[op >> 4]) +
                     "0123456789abcdef"[op & 15] + " pops " + std::to_string(n) +
                     " items, the stack holds " + std::to_string(groups.back()) +
                     " above its mark");
      groups.back() = groups.back() - n + pushes;
    };
    auto toMark = [&](uint64_t below, uint64_t pushes) {  // pops to the topmost mark and the mark
      if (groups.size() < 2) fail(at, "an opcode that needs a mark, with none on the stack");
      groups.pop_back();
      pops(below, below + pushes);
    };
    // DICT and SETITEMS take (key, value) pairs above their mark. Python refuses an odd count;
    // LibTorch 1.13 reads the missing value from past its stack's end (found by the fuzzer).
    auto pairs = [&]() {
      if (groups.size() >= 2 && groups.back() % 2 != 0)
        fail(at, "a dict built from " + std::to_string(groups.back()) +
                     " items, not (key, value) pairs");
    };
    auto put = [&](uint64_t index) {
      if (index > p.size())
        fail(at, "memo index " + std::to_string(index) + " in a pickle of " +
                     std::to_string(p.size()) + " bytes");
      pops(1, 1);
      memo.insert(index);
    };
    auto get = [&](uint64_t index) {
      if (!memo.count(index))
        fail(at, "memo slot " + std::to_string(index) + " read before it is written");
      pops(0, 1);
    };
    auto decimal = [&](std::string_view text) {
      if (text.empty() || text.size() > 18 ||
          text.find_first_not_of("0123456789") != std::string_view::npos)
        fail(at, "a memo index that is not a number");
      return std::stoull(std::string(text));
    };
    switch (op) {
      case '.':  // STOP
        if (groups.size() != 1 || groups.back() != 1)
          fail(at, "STOP with the stack not holding exactly one value");
        return;
      case 0x80: fixed(1); break;  // PROTO
      case 0x95: {
        const uint64_t n = fixed(8);
        need(i, n, "a frame");
        break;
      }                                      // FRAME
      case '(': groups.push_back(0); break;  // MARK
      case 'K':
      case 0x82:
        fixed(1);
        pops(0, 1);
        break;  // BININT1, EXT1
      case 'M':
      case 0x83:
        fixed(2);
        pops(0, 1);
        break;  // BININT2, EXT2
      case 'J':
      case 0x84:
        fixed(4);
        pops(0, 1);
        break;  // BININT, EXT4
      case 'G':
        fixed(8);
        pops(0, 1);
        break;  // BINFLOAT
      case 0x8a:
      case 'U':
      case 0x8c:
      case 'C':
        length(1);
        pops(0, 1);
        break;
      case 0x8b:
      case 'T':
      case 'X':
      case 'B':
        length(4);
        pops(0, 1);
        break;
      case 0x8d:
      case 0x8e:
      case 0x96:
        length(8);
        pops(0, 1);
        break;
      case 'I':
      case 'L':
      case 'F':
      case 'S':
      case 'V':
      case 'P':
        line();
        pops(0, 1);
        break;
      case 'c':
        line();
        line();
        pops(0, 1);
        break;  // GLOBAL
      case 'N':
      case 0x88:
      case 0x89:
      case ']':
      case ')':
      case '}':
      case 0x8f:
      case 0x97: pops(0, 1); break;
      case 'q': put(fixed(1)); break;         // BINPUT
      case 'r': put(fixed(4)); break;         // LONG_BINPUT: LibTorch resizes its memo to it
      case 'p': put(decimal(line())); break;  // PUT
      case 0x94: put(memo.size()); break;     // MEMOIZE
      case 'h': get(fixed(1)); break;         // BINGET
      case 'j': get(fixed(4)); break;         // LONG_BINGET
      case 'g': get(decimal(line())); break;  // GET
      case '0': pops(1, 0); break;            // POP
      case '1': toMark(0, 0); break;          // POP_MARK
      case '2': pops(1, 2); break;            // DUP
      case 'Q':
      case 0x85:
      case 0x98: pops(1, 1); break;  // BINPERSID, TUPLE1, READONLY_BUFFER
      case 0x86:
      case 'R':
      case 0x81:
      case 0x93: pops(2, 1); break;  // TUPLE2, REDUCE, NEWOBJ, STACK_GLOBAL
      case 0x87:
      case 0x92: pops(3, 1); break;  // TUPLE3, NEWOBJ_EX
      case 'a':
      case 'b': pops(2, 1); break;  // APPEND, BUILD
      case 's': pops(3, 1); break;  // SETITEM
      case 't':
      case 'l':
      case 0x91: toMark(0, 1); break;  // TUPLE, LIST, FROZENSET
      case 'd':
        pairs();
        toMark(0, 1);
        break;  // DICT
      case 'i':
        line();
        line();
        toMark(0, 1);
        break;   // INST
      case 'o':  // OBJ: its class is the mark's first item
        if (groups.back() < 1) fail(at, "OBJ without a class above its mark");
        toMark(0, 1);
        break;
      case 'e':
      case 0x90: toMark(1, 0); break;  // APPENDS, ADDITEMS
      case 'u':
        pairs();
        toMark(1, 0);
        break;  // SETITEMS
      default: fail(at, "not a pickle opcode");
    }
  }
  fail(i, "the pickle ends without STOP");
}

}  // namespace

// Long by design (over 80 lines): a linear checklist, one check per archive rule, in file order.
ArchiveRecords checkTorchArchive(std::string_view data, const std::string& what) {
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
    b.fail(
        "a zip64 archive (over 4 GiB or 65535 entries), larger than any checkpoint this toolkit "
        "writes or reads");
  if (cd_offset > eocd) b.fail("the zip directory starts past its end");
  if (entries == 0) b.fail("an empty zip archive");
  std::map<std::string, ArchiveRecord> records;  // by name (only stored ones are read below)
  ArchiveRecords by_offset;
  std::set<std::string> folded_names;
  std::string first;
  size_t at = cd_offset;
  for (uint64_t e = 0; e < entries; ++e) {
    if (!b.signature(at, "PK\x01\x02"))
      b.fail("zip directory entry " + std::to_string(e) + " is corrupt");
    const uint64_t method = b.le(at + 10, 2), packed = b.le(at + 20, 4), size = b.le(at + 24, 4);
    const uint64_t name_len = b.le(at + 28, 2), extra_len = b.le(at + 30, 2),
                   comment_len = b.le(at + 32, 2);
    const uint64_t crc = b.le(at + 16, 4), local = b.le(at + 42, 4);
    if (at + 46 + name_len > data.size()) b.fail("truncated (a zip entry name)");
    const std::string name(data.substr(at + 46, name_len));
    if (b.le(at + 8, 2) & (1 | 32 | 64)) b.fail("zip entry '" + name + "' is encrypted");
    // miniz reads a directory entry (name ending in '/', or the DOS directory attribute) as empty
    if ((!name.empty() && name.back() == '/') || (b.le(at + 38, 4) & 0x10))
      b.fail("zip entry '" + name + "' is a directory");
    std::string folded =
        name;  // LibTorch looks records up ignoring case ("data.pkL" is its data.pkl)
    for (char& c : folded) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const auto endsWith = [&](std::string_view end) {
      return folded.size() >= end.size() &&
             folded.compare(folded.size() - end.size(), end.size(), end) == 0;
    };
    const bool pickle = endsWith(".pkl");  // data.pkl, constants.pkl
    const bool version = endsWith("version");
    if ((pickle || version) && (method != 0 || packed != size))
      b.fail("zip entry '" + name + "' is compressed (torch.save stores its pickles uncompressed)");
    // Other entries (TorchScript's code) may be deflated; miniz allocates the declared size, so it
    // must be one deflate can reach (at most 1032:1).
    if (method != 0 && (method != 8 || size > 1032 * packed + 1024))
      b.fail("zip entry '" + name + "' is compressed with method " + std::to_string(method) +
             " to " + std::to_string(packed) + " bytes from " + std::to_string(size));
    if (method == 0 && packed != size) b.fail("zip entry '" + name + "' is stored with two sizes");
    if (!b.signature(local, "PK\x03\x04")) b.fail("zip entry '" + name + "' has no local header");
    const uint64_t start = local + 30 + b.le(local + 26, 2) + b.le(local + 28, 2);
    if (start > cd_offset || packed > cd_offset - start)
      b.fail("zip entry '" + name + "' claims " + std::to_string(packed) +
             " bytes, more than the file holds");
    if (pickle) walkPickle(Bytes{data.substr(start, packed), what}, name);
    if (e == 0) first = name;
    if (!folded_names.insert(folded).second) b.fail("zip entry '" + name + "' appears twice");
    const ArchiveRecord record{data.substr(start, packed), static_cast<uint32_t>(crc), method == 0};
    records.emplace(name, record);
    by_offset[start] = record;
    at += 46 + name_len + extra_len + comment_len;
  }
  // What LibTorch's reader constructor checks, checked here first: when its constructor throws,
  // the half-built reader leaks miniz's state (every bad file would leak a few hundred bytes).
  const size_t slash = first.find('/');
  if (slash == std::string::npos)
    b.fail("zip entry '" + first + "' is not in the archive's folder");
  const std::string folder = first.substr(0, slash + 1);
  auto version = records.find(folder + ".data/version");
  if (version == records.end()) version = records.find(folder + "version");
  if (version == records.end()) b.fail("no " + folder + "version record");
  const std::string_view text = version->second.bytes;
  const uLong crc = ::crc32(::crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(text.data()),
                            static_cast<uInt>(text.size()));
  if (!version->second.crcMatches(crc)) b.fail("zip entry '" + version->first + "' fails its CRC");
  const std::string_view digits = text.substr(0, text.find_last_not_of('\n') + 1);
  const bool numeric = !digits.empty() && digits.size() <= 4 &&
                       digits.find_first_not_of("0123456789") == std::string_view::npos;
  const uint64_t number = numeric ? std::stoull(std::string(digits)) : 0;
  if (number < caffe2::serialize::kMinSupportedFileFormatVersion ||
      number > caffe2::serialize::kMaxSupportedFileFormatVersion)
    b.fail("file format version '" + std::string(text.substr(0, 16)) + "' (this LibTorch reads " +
           std::to_string(caffe2::serialize::kMinSupportedFileFormatVersion) + " to " +
           std::to_string(caffe2::serialize::kMaxSupportedFileFormatVersion) + ")");
  return by_offset;
}

}  // namespace smartway::model
