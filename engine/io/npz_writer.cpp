#include "engine/io/npz_writer.hpp"

#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <climits>
#include <exception>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace skelarm::io {
namespace {

/// Bytes compressed (or checksummed) between two checks of the cancel callback.
constexpr std::size_t kSliceBytes = std::size_t{1} << 20;
constexpr std::uint16_t kMethodStored = 0;
constexpr std::uint16_t kMethodDeflated = 8;
/// Version needed to extract: 2.0 (deflate), 4.5 (zip64).
constexpr std::uint16_t kVersionDeflate = 20;
constexpr std::uint16_t kVersionZip64 = 45;
/// "Version made by" high byte: Unix, so the external attributes are a mode.
constexpr std::uint16_t kMadeByUnix = 3 << 8;
/// General purpose flag bit 11: the name is UTF-8.
constexpr std::uint16_t kFlagUtf8 = 1 << 11;
/// MS-DOS date of 1980-01-01 (the earliest a zip can say) and time 00:00:00, as numpy writes.
constexpr std::uint16_t kDosDate1980 = (0 << 9) | (1 << 5) | 1;
constexpr std::uint16_t kDosMidnight = 0;
/// External attributes: Unix mode 0100644 (a regular file, rw-r--r--) in the high 16 bits.
constexpr std::uint32_t kMemberAttributes = std::uint32_t{0100644} << 16;
constexpr std::uint32_t kLocalSignature = 0x04034b50;
constexpr std::uint32_t kCentralSignature = 0x02014b50;
constexpr std::uint32_t kEndSignature = 0x06054b50;
constexpr std::uint32_t kZip64EndSignature = 0x06064b50;
constexpr std::uint32_t kZip64LocatorSignature = 0x07064b50;
constexpr std::uint16_t kZip64ExtraId = 0x0001;
constexpr std::size_t kLocalHeaderBytes = 30;
constexpr std::size_t kCentralHeaderBytes = 46;
constexpr std::size_t kEndBytes = 22;
constexpr std::size_t kZip64EndBytes = 56;
constexpr std::size_t kZip64LocatorBytes = 20;

[[noreturn]] void cancelled_error() {
  throw std::runtime_error("write_zip: the write was cancelled");
}

void check_cancel(bool (*cancelled)()) {
  if (cancelled != nullptr && cancelled()) cancelled_error();
}

/// A member compressed: its method, CRC-32 and size, and its deflated bytes (empty when stored:
/// the input's own bytes are copied into the archive).
struct Packed {
  std::uint16_t method = kMethodStored;
  std::uint32_t crc = 0;
  std::uint64_t size = 0;
  DeflatedBytes deflated;
  std::uint64_t packed_size() const { return method == kMethodStored ? size : deflated.size; }
};

/// CRC-32 of `head` then `body`, a slice at a time.
std::uint32_t member_crc(const ZipMemberInput& m, bool (*cancelled)()) {
  uLong crc = crc32_z(0, Z_NULL, 0);
  for (const std::span<const std::uint8_t> part : {m.head, m.body})
    for (std::size_t at = 0; at < part.size(); at += kSliceBytes) {
      check_cancel(cancelled);
      crc = crc32_z(crc, part.data() + at, std::min(kSliceBytes, part.size() - at));
    }
  return static_cast<std::uint32_t>(crc);
}

/// `m` deflated, or stored when deflate leaves more than kZipStoreAboveRatio of its bytes.
Packed pack_member(const ZipMemberInput& m, bool (*cancelled)()) {
  Packed p{.crc = member_crc(m, cancelled), .size = m.head.size() + m.body.size(), .deflated = {}};
  DeflatedBytes deflated = raw_deflate(m.head, m.body, 1, Z_DEFAULT_STRATEGY, cancelled);
  if (static_cast<double>(deflated.size) > kZipStoreAboveRatio * static_cast<double>(p.size))
    return p;
  p.method = kMethodDeflated;
  p.deflated = std::move(deflated);
  return p;
}

std::size_t total_bytes(std::span<const ZipMemberInput> members) {
  std::size_t bytes = 0;
  for (const ZipMemberInput& m : members)
    bytes += m.head.size() + m.body.size();
  return bytes;
}

/// Every member stored, on this thread.
std::vector<Packed> store_members(std::span<const ZipMemberInput> members, bool (*cancelled)()) {
  std::vector<Packed> packed;
  packed.reserve(members.size());
  for (const ZipMemberInput& m : members)
    packed.push_back(
        {.crc = member_crc(m, cancelled), .size = m.head.size() + m.body.size(), .deflated = {}});
  return packed;
}

unsigned pack_threads(std::span<const ZipMemberInput> members, const ZipWriteOptions& options) {
  return options.threads != 0 ? options.threads
                              : zip_deflate_threads(members, std::thread::hardware_concurrency());
}

/// Every member packed, the largest first, on `threads` threads (this one among them).
std::vector<Packed> pack_members(std::span<const ZipMemberInput> members, unsigned threads,
                                 bool (*cancelled)()) {
  std::vector<std::size_t> order(members.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto bytes = [&](std::size_t i) { return members[i].head.size() + members[i].body.size(); };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return bytes(a) > bytes(b); });
  std::vector<Packed> packed(members.size());
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(std::max(threads, 1u));
  const auto work = [&](std::size_t worker) {
    try {
      for (std::size_t k = next++; k < order.size() && !failed; k = next++)
        packed[order[k]] = pack_member(members[order[k]], cancelled);
    } catch (...) {
      errors[worker] = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads);
  try {
    for (unsigned t = 1; t < threads; ++t)
      pool.emplace_back(work, t);
  } catch (const std::system_error&) {
    // No thread to be had (RLIMIT_NPROC, or RLIMIT_AS too tight for its stack): the threads
    // that started and this one share the members.
  }
  work(0);
  for (std::thread& t : pool)
    t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return packed;
}

void put16(std::vector<std::uint8_t>& out, std::uint64_t v) {
  out.push_back(static_cast<std::uint8_t>(v));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}
void put32(std::vector<std::uint8_t>& out, std::uint64_t v) {
  put16(out, v & 0xFFFFu);
  put16(out, (v >> 16) & 0xFFFFu);
}
void put64(std::vector<std::uint8_t>& out, std::uint64_t v) {
  put32(out, v & 0xFFFFFFFFu);
  put32(out, v >> 32);
}

/// Where and how one member is laid out in the archive.
struct Entry {
  const ZipMemberInput* input;
  Packed* packed;
  std::uint64_t offset;  ///< of its local header
  std::uint64_t zip64_from;
  bool big(std::uint64_t v) const { return v >= zip64_from; }
  bool local_zip64() const { return big(packed->size) || big(packed->packed_size()); }
  std::uint16_t version() const {
    return local_zip64() || big(offset) ? kVersionZip64 : kVersionDeflate;
  }
  std::uint16_t flags() const {
    const std::string& n = input->name;
    return std::any_of(n.begin(), n.end(),
                       [](char c) { return static_cast<unsigned char>(c) >= 0x80; })
               ? kFlagUtf8
               : 0;
  }
  std::size_t local_bytes() const {
    return kLocalHeaderBytes + input->name.size() + (local_zip64() ? 20 : 0) +
           packed->packed_size();
  }
  /// The central directory's zip64 fields: the sizes and offset that do not fit 32 bits.
  std::vector<std::uint64_t> central_zip64() const {
    std::vector<std::uint64_t> fields;
    for (const std::uint64_t v : {packed->size, packed->packed_size(), offset})
      if (big(v)) fields.push_back(v);
    return fields;
  }
};

/// `v`, or 0xFFFFFFFF when it goes in a zip64 field instead.
std::uint64_t field32(const Entry& e, std::uint64_t v) {
  return e.big(v) ? 0xFFFFFFFFu : v;
}

/// The fields local and central headers share: version needed to flags … sizes.
void put_common(std::vector<std::uint8_t>& out, const Entry& e) {
  put16(out, e.version());
  put16(out, e.flags());
  put16(out, e.packed->method);
  put16(out, kDosMidnight);
  put16(out, kDosDate1980);
  put32(out, e.packed->crc);
}

void put_local(std::vector<std::uint8_t>& out, const Entry& e) {
  put32(out, kLocalSignature);
  put_common(out, e);
  // A zip64 local header carries both sizes in its extra field.
  const bool zip64 = e.local_zip64();
  put32(out, zip64 ? 0xFFFFFFFFu : e.packed->packed_size());
  put32(out, zip64 ? 0xFFFFFFFFu : e.packed->size);
  put16(out, e.input->name.size());
  put16(out, zip64 ? 20 : 0);
  out.insert(out.end(), e.input->name.begin(), e.input->name.end());
  if (zip64) {
    put16(out, kZip64ExtraId);
    put16(out, 16);
    put64(out, e.packed->size);
    put64(out, e.packed->packed_size());
  }
  if (e.packed->method == kMethodStored) {
    out.insert(out.end(), e.input->head.begin(), e.input->head.end());
    out.insert(out.end(), e.input->body.begin(), e.input->body.end());
  } else {
    const std::span<const std::uint8_t> deflated = e.packed->deflated.bytes();
    out.insert(out.end(), deflated.begin(), deflated.end());
    e.packed->deflated.data.reset();  // copied: free it before the next member is copied
  }
}

void put_central(std::vector<std::uint8_t>& out, const Entry& e) {
  const std::vector<std::uint64_t> zip64 = e.central_zip64();
  put32(out, kCentralSignature);
  put16(out, kMadeByUnix | e.version());
  put_common(out, e);
  put32(out, field32(e, e.packed->packed_size()));
  put32(out, field32(e, e.packed->size));
  put16(out, e.input->name.size());
  put16(out, zip64.empty() ? 0 : 4 + 8 * zip64.size());
  put16(out, 0);  // comment
  put16(out, 0);  // disk
  put16(out, 0);  // internal attributes
  put32(out, kMemberAttributes);
  put32(out, field32(e, e.offset));
  out.insert(out.end(), e.input->name.begin(), e.input->name.end());
  if (!zip64.empty()) {
    put16(out, kZip64ExtraId);
    put16(out, 8 * zip64.size());
    for (const std::uint64_t v : zip64)
      put64(out, v);
  }
}

/// The end records: zip64 end and locator when a count, size or offset needs them, then the
/// end of central directory.
void put_end(std::vector<std::uint8_t>& out, std::uint64_t entries, std::uint64_t directory_at,
             std::uint64_t directory_bytes, std::uint64_t zip64_from) {
  const bool zip64 =
      entries >= 0xFFFFu || directory_at >= zip64_from || directory_bytes >= zip64_from;
  if (zip64) {
    const std::uint64_t end64_at = out.size();
    put32(out, kZip64EndSignature);
    put64(out, kZip64EndBytes - 12);
    put16(out, kMadeByUnix | kVersionZip64);
    put16(out, kVersionZip64);
    put32(out, 0);
    put32(out, 0);
    put64(out, entries);
    put64(out, entries);
    put64(out, directory_bytes);
    put64(out, directory_at);
    put32(out, kZip64LocatorSignature);
    put32(out, 0);
    put64(out, end64_at);
    put32(out, 1);
  }
  put32(out, kEndSignature);
  put16(out, 0);
  put16(out, 0);
  put16(out, zip64 ? 0xFFFFu : entries);
  put16(out, zip64 ? 0xFFFFu : entries);
  put32(out, zip64 ? 0xFFFFFFFFu : directory_bytes);
  put32(out, zip64 ? 0xFFFFFFFFu : directory_at);
  put16(out, 0);  // comment
}

}  // namespace

DeflatedBytes raw_deflate(std::span<const std::uint8_t> head, std::span<const std::uint8_t> body,
                          int level, int strategy, bool (*cancelled)()) {
  z_stream z{};
  if (deflateInit2(&z, level, Z_DEFLATED, -15, 8, strategy) != Z_OK)
    throw std::runtime_error("write_zip: zlib cannot start deflate");
  const std::unique_ptr<z_stream, int (*)(z_stream*)> end(&z, &deflateEnd);
  const std::size_t bound = deflateBound(&z, head.size() + body.size());
  DeflatedBytes out{.data = std::make_unique_for_overwrite<std::uint8_t[]>(bound)};
  const auto run = [&](const std::uint8_t* data, std::size_t n, int flush) {
    z.next_in = const_cast<Bytef*>(data);  // zlib only reads the input
    z.avail_in = static_cast<uInt>(n);
    int rc = Z_OK;
    do {
      z.next_out = out.data.get() + z.total_out;
      z.avail_out = static_cast<uInt>(std::min<std::size_t>(bound - z.total_out, UINT_MAX));
      rc = deflate(&z, flush);
      if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR)
        throw std::runtime_error("write_zip: zlib deflate failed");
    } while (z.avail_in > 0 || (flush == Z_FINISH && rc != Z_STREAM_END));
  };
  for (const std::span<const std::uint8_t> part : {head, body})
    for (std::size_t at = 0; at < part.size(); at += kSliceBytes) {
      check_cancel(cancelled);
      run(part.data() + at, std::min(kSliceBytes, part.size() - at), Z_NO_FLUSH);
    }
  run(nullptr, 0, Z_FINISH);
  out.size = z.total_out;
  return out;
}

unsigned zip_deflate_threads(std::span<const ZipMemberInput> members, unsigned cores) {
  const std::size_t by_size = std::max<std::size_t>(1, total_bytes(members) / kZipBytesPerThread);
  return static_cast<unsigned>(std::min({by_size, std::max<std::size_t>(members.size(), 1),
                                         static_cast<std::size_t>(std::max(cores, 1u))}));
}

std::vector<std::uint8_t> write_zip(std::span<const ZipMemberInput> members,
                                    const ZipWriteOptions& options) {
  for (const ZipMemberInput& m : members)
    if (m.name.size() > 0xFFFFu)
      throw std::invalid_argument("write_zip: a member name is longer than 65535 bytes");
  check_cancel(options.cancelled);
  std::vector<Packed> packed =
      total_bytes(members) < options.deflate_from_bytes
          ? store_members(members, options.cancelled)
          : pack_members(members, pack_threads(members, options), options.cancelled);
  std::vector<Entry> entries;
  std::uint64_t at = 0;
  std::size_t directory_bytes = 0;
  for (std::size_t i = 0; i < members.size(); ++i) {
    entries.push_back({.input = &members[i],
                       .packed = &packed[i],
                       .offset = at,
                       .zip64_from = options.zip64_from});
    at += entries.back().local_bytes();
    const std::size_t extra = entries.back().central_zip64().size();
    directory_bytes += kCentralHeaderBytes + members[i].name.size() + (extra ? 4 + 8 * extra : 0);
  }
  std::vector<std::uint8_t> out;
  out.reserve(at + directory_bytes + kZip64EndBytes + kZip64LocatorBytes + kEndBytes);
  for (const Entry& e : entries)
    put_local(out, e);
  const std::uint64_t directory_at = out.size();
  for (const Entry& e : entries)
    put_central(out, e);
  put_end(out, entries.size(), directory_at, out.size() - directory_at, options.zip64_from);
  return out;
}

}  // namespace skelarm::io
