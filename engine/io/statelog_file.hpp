#pragma once
/// @file StateLog files (.sklog.npz, spec/statelog-format.md): a NumPy .npz archive with
/// time.npy, one <channel>.npy per channel in recording order and __meta__.npy (TOML text),
/// deflate-compressed like numpy.savez_compressed (members that barely compress are stored).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "engine/io/npy.hpp"
#include "engine/sim/meta.hpp"
#include "engine/sim/state_log.hpp"

namespace skelarm::io {

/// The most uncompressed bytes all members of one log may declare together by default (an array
/// of 2 GB, or a zip bomb, is refused before it is inflated); far above any real log. The
/// command line's --max-log-gib (io::work_limits().max_log_gib) sets another cap.
inline constexpr std::size_t kMaxLogDataBytes = std::size_t{1} << 30;

/// Write `log` to `path` atomically: the archive goes to a temporary file in the same folder
/// that is then renamed over `path`, so `path` is either the complete new file or untouched.
/// created_at is stamped with utc_timestamp_now() when the log's is empty. The bytes depend
/// only on the log (zip times are fixed at 1980-01-01 00:00). Throws
/// std::filesystem::filesystem_error naming `path` when it cannot be written, and
/// std::invalid_argument when the log cannot be represented (a channel whose data does not
/// match its width and the frame count, a string that is not UTF-8, an `unknown` key that
/// collides with one the writer sets).
void write_state_log(const StateLog& log, const std::filesystem::path& path);

/// A check that writing a log calls while it compresses the members (a long stage: about 50 MB/s
/// of float64 data per core), from every compressing thread; when it returns true the write is
/// abandoned with std::runtime_error and nothing is written. The CLI installs its signal check;
/// null (the default) never cancels.
void set_log_write_cancel_check(bool (*cancelled)());

/// Write `log` (the same bytes) to a stream, e.g. stdout. Throws std::ios_base::failure when
/// the stream fails, std::invalid_argument as above.
void write_state_log(const StateLog& log, std::ostream& out);

/// The bytes write_state_log writes.
std::vector<std::uint8_t> write_state_log_bytes(const StateLog& log);

/// Read a .sklog.npz, e.g. one written by write_state_log or by the Python implementation. The
/// file is read as read_input_file reads input: a regular file of at most kMaxLogInputBytes
/// (a FIFO, device or folder is refused before anything is read).
/// Channels come in archive order with the unit, label and columns of [channels.<name>] (empty
/// when undescribed); the arm from [skeleton] (its gravity from [extra.run] grav_vec when that
/// is two numbers, else zero); [extra] into `extra`; every other top-level key, and keys of
/// [skeleton] and [channels.<name>] this reader does not know (and [channels.time]), into
/// `unknown` at the same path, so they are written back in place. Unknown keys inside a
/// [[skeleton.links]] entry are errors. Throws LogFormatError naming the file and the member
/// for anything else: not a zip archive, a member that is not NAME.npy, two members of one
/// name, a missing time.npy or __meta__.npy, a bad NPY member (see decode_npy), a channel whose
/// row count differs from time's, or metadata that is not TOML or breaks the schema.
StateLog read_state_log(const std::filesystem::path& path);

/// As read_state_log, from the bytes of a file; `name` is the file name messages use.
StateLog read_state_log_bytes(std::span<const std::uint8_t> bytes, std::string name);

/// The metadata tree stored in __meta__.npy for `log`, with `created_at` as the timestamp:
/// schema_version, created_at, producer, [skeleton], [channels.*], [extra], merged with
/// `log.unknown` (plain keys before the sections of the table they join, tables after).
MetaValue state_log_meta(const StateLog& log, const std::string& created_at);

/// One member of an .npz archive: its name ("q.npy") and its bytes (an NPY array).
struct NpzMember {
  std::string name;
  std::vector<std::uint8_t> bytes;
  bool operator==(const NpzMember&) const = default;
};

/// A zip archive of `members` in the given order, each deflated (method 8, zlib level 1) or
/// stored when deflate saves less than 10 % of it (io::write_zip, the members compressed in
/// parallel), every time stamp 1980-01-01 00:00 and mode 0644: identical input gives identical
/// bytes.
std::vector<std::uint8_t> write_npz(std::span<const NpzMember> members);
/// The members of a zip archive in archive order, decompressed and checked (CRC, size) with a
/// bounded buffer. Before inflating, the declared sizes must sum to at most kMaxLogDataBytes,
/// and a member's NPY header must describe data of its declared size ('<f8' arrays and 0-d
/// '<U…' strings; check_npy_data_size's message otherwise); a member inflating past its
/// declared size is refused. A member whose NPY header the decoders refuse from the header
/// alone (not NPY, another dtype, Fortran order) keeps only its first bytes (the NPY prefix
/// and the header it announces). Throws LogFormatError naming `name` (and the member) when the
/// bytes are not a zip archive or a member cannot be read.
std::vector<NpzMember> read_npz(std::span<const std::uint8_t> bytes, const std::string& name);

/// The current UTC time as ISO 8601 with microseconds, e.g. "2026-12-13T15:06:33.252407+00:00".
std::string utc_timestamp_now();

}  // namespace skelarm::io
