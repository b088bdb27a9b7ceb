#pragma once
/// @file Writing zip archives of NPY members (.npz, .sklog.npz) with zlib: each member is
/// deflated (raw deflate, level 1) or stored, the members in parallel on up to as many threads
/// as there are cores, and the archive laid out in memory (local headers, central directory,
/// zip64 records only where a size or offset needs them). Reading stays with libzip
/// (statelog_file.cpp); this writer needs no libzip, libcrypto or libbz2 in the process.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace skelarm::io {

/// One member to write: its name and its bytes, `head` followed by `body` (both borrowed: the
/// caller keeps them alive until write_zip returns).
struct ZipMemberInput {
  std::string name;
  std::span<const std::uint8_t> head{};
  std::span<const std::uint8_t> body{};
};

/// How write_zip works; the defaults are what skelarm writes.
struct ZipWriteOptions {
  /// Threads that compress members; 0 chooses by the members' size and the cores
  /// (zip_deflate_threads).
  unsigned threads = 0;
  /// A size or offset at or above this is written in zip64 form (tests lower it to exercise
  /// the zip64 records without 4 GiB of data).
  std::uint64_t zip64_from = 0xFFFFFFFFu;
  /// Called between slices of compression on every thread; true abandons the write with
  /// std::runtime_error("... cancelled"). Null never cancels.
  bool (*cancelled)() = nullptr;
  /// Members whose bytes add up to less than this are all stored, none deflated.
  std::size_t deflate_from_bytes = 0;
};

/// A zip archive of `members` in the given order: each one deflated at zlib level 1, or stored
/// when deflate leaves more than kZipStoreAboveRatio of its bytes (or when all members add up
/// to less than options.deflate_from_bytes); every time stamp 1980-01-01
/// 00:00, Unix mode 0644, UTF-8 names flagged. Identical input gives identical bytes whatever
/// the thread count. Throws std::invalid_argument for a name longer than 65 535 bytes,
/// std::runtime_error when zlib fails or the write is cancelled.
std::vector<std::uint8_t> write_zip(std::span<const ZipMemberInput> members,
                                    const ZipWriteOptions& options = {});

/// A member is stored, not deflated, when deflate leaves more than this fraction of its bytes
/// (float64 channels that barely compress, e.g. the short reach's dq and tau at 0.95: storing
/// costs < 10 % size and spares every later inflate).
inline constexpr double kZipStoreAboveRatio = 0.9;
/// What skelarm's StateLog files use as ZipWriteOptions::deflate_from_bytes: a log of less
/// than 256 KiB is stored whole. Deflating the 2 s reach's 115 KB log takes about 2 ms of CPU
/// (a third of `run --no-render`, with a thread and 270 KB of zlib state per member) and saves
/// 21 KB; from 256 KiB on, the saving (about 20 % of float64 channels) is worth its time.
inline constexpr std::size_t kLogDeflateFromBytes = 256 * 1024;
/// Members' bytes per compressing thread: below this a second thread costs more than it saves
/// (tests/bench/log_bench.cpp, BM_LogWriteZip).
inline constexpr std::size_t kZipBytesPerThread = 16 * 1024;

/// The threads write_zip uses for `members` when options.threads is 0: one per
/// kZipBytesPerThread of data, at most one per member and at most `cores`.
unsigned zip_deflate_threads(std::span<const ZipMemberInput> members, unsigned cores);

/// Deflated bytes in a buffer that is not zero-filled first (deflate's worst-case bound is
/// larger than its output; the pages it does not write are never touched).
struct DeflatedBytes {
  std::unique_ptr<std::uint8_t[]> data;
  std::size_t size = 0;
  /// The deflated bytes.
  std::span<const std::uint8_t> bytes() const { return {data.get(), size}; }
};

/// `head` then `body` as one raw deflate stream (no zlib or gzip wrapper) at zlib `level` and
/// `strategy` (Z_DEFAULT_STRATEGY, Z_FILTERED, Z_HUFFMAN_ONLY, Z_RLE). `cancelled` as in
/// ZipWriteOptions.
DeflatedBytes raw_deflate(std::span<const std::uint8_t> head, std::span<const std::uint8_t> body,
                          int level, int strategy, bool (*cancelled)() = nullptr);

}  // namespace skelarm::io
