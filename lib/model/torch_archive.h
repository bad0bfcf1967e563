#pragma once
// Layer model: encoders, fusion, transformer, NMS, weight import, checkpoints (LibTorch). Never
// touches the simulator, datasets or any file other than weights and checkpoints.
//
// A structural check of torch.save's zip archives before LibTorch's reader sees them. LibTorch
// 1.13 trusts sizes in the file: miniz allocates each record's declared uncompressed size, and
// the unpickler allocates (and zero-fills) a string as long as its 4-byte length prefix says,
// before finding that the bytes are not there. A 1 KiB hostile file could make it touch 4 GiB
// per string. The check needs no torch: every zip entry must lie inside the file, pickles and
// the version record stored (torch.save never compresses them), other entries deflated at most
// as far as deflate can reach, and every length-prefixed argument of each pickle must fit in the
// bytes that remain. It also checks what LibTorch's reader constructor would throw on (no
// folder, no valid version record, duplicate names), because a throwing constructor leaks
// miniz's state.
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace smartway::model {

/// One record of the archive, as its zip directory describes it.
struct ArchiveRecord {
  std::string_view bytes;  ///< the record as the file holds it (compressed unless `stored`)
  /// Of the uncompressed contents, from the zip directory; 0: not recorded (torch.save under
  /// torch.serialization.set_crc32_options(False) in newer PyTorch writes 0), so not checked.
  uint32_t crc32 = 0;
  bool stored = false;  ///< uncompressed, as torch.save writes every record

  /// Whether `computed`, the CRC-32 of the uncompressed contents, is what the directory records
  /// (always, where it records none).
  bool crcMatches(uint64_t computed) const { return crc32 == 0 || computed == crc32; }
};
/// The records of an archive by the file offset of their first byte (what LibTorch's
/// PyTorchStreamReader::getRecordOffset gives for a name).
using ArchiveRecords = std::map<uint64_t, ArchiveRecord>;

/// Throws core::InputError("<what>: <reason>") when `bytes` is not a well-formed torch.save zip
/// archive in the sense above, or when a pickle in it is malformed (walkPickle in the .cpp: lengths,
/// stack, memo and STOP checked as pickletools does). Returns its records, which lie inside `bytes`.
ArchiveRecords checkTorchArchive(std::string_view bytes, const std::string& what);

}  // namespace smartway::model
