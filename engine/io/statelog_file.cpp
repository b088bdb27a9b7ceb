#include "engine/io/statelog_file.hpp"

#include "engine/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zip.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <ios>
#include <iterator>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <span>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>

#include "engine/io/input_file.hpp"
#include "engine/io/meta_toml.hpp"
#include "engine/io/npz_writer.hpp"
#include "engine/io/printable.hpp"
#include "engine/io/run_record.hpp"
#include "engine/io/toml_depth.hpp"
#include "engine/io/work_limits.hpp"

namespace skelarm::io {
namespace {

/// The most uncompressed bytes one log read may hold: --max-log-gib when it is set (a finite
/// work_limits().max_log_gib), else kMaxLogDataBytes.
std::size_t log_data_cap() {
  const double gib = work_limits().max_log_gib;
  if (!std::isfinite(gib)) return kMaxLogDataBytes;
  return static_cast<std::size_t>(std::min(gib * 1073741824.0, 1e18));
}

namespace fs = std::filesystem;
using Table = MetaValue::Table;
using Array = MetaValue::Array;

constexpr char kTime[] = "time";
constexpr char kMeta[] = "__meta__";
constexpr char kMetaMember[] = "__meta__.npy";
constexpr char kSuffix[] = ".npy";
constexpr std::int64_t kSchemaVersion = 1;
/// Bytes inflated from a zip member at a time.
constexpr std::size_t kReadChunk = 64 * 1024;
/// The fixed start of an NPY 1.0 member: magic (6), version (2), header length (2).
constexpr std::size_t kNpyPrefixBytes = 10;
/// Link fields of [[skeleton.links]], in the order they are written.
constexpr const char* kLinkKeys[] = {"length", "m", "i", "rgx", "rgy", "qmin", "qmax"};

// ---------------------------------------------------------------------------------------------
// Zip archives in memory (written by npz_writer, read with libzip)

using Member = NpzMember;

struct ZipDiscard {
  void operator()(zip_t* z) const { zip_discard(z); }
};
struct ZipFileClose {
  void operator()(zip_file_t* f) const { zip_fclose(f); }
};
struct ZipSourceFree {
  void operator()(zip_source_t* s) const { zip_source_free(s); }
};

/// The message of a zip_error_t, which is then released.
std::string take_message(zip_error_t& err) {
  std::string msg = zip_error_strerror(&err);
  zip_error_fini(&err);
  return msg;
}

/// Why an archive member cannot be called `member` (libzip stores UTF-8 names without C0
/// control characters or DEL, so neither side accepts one the other would refuse), or nullopt.
std::optional<std::string> member_name_defect(std::string_view member) {
  try {
    (void)utf8_to_utf32(member);
  } catch (const std::invalid_argument& err) {
    return "is not UTF-8 (" + std::string(err.what()) + ")";
  }
  for (const char c : member)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      char code[16];
      std::snprintf(code, sizeof code, "U+%04X", static_cast<unsigned>(c));
      return std::string("has a control character (") + code + ")";
    }
  return std::nullopt;
}

/// The check set_log_write_cancel_check installed (null: writes are never cancelled).
std::atomic<bool (*)()> g_write_cancelled{nullptr};

/// A member to write: `head` then `body`, which the caller keeps alive until the archive is
/// built (the log's own arrays: the data is not copied).
struct MemberSource {
  std::string name;
  std::vector<std::uint8_t> head;
  std::span<const std::uint8_t> body{};
};

std::vector<std::uint8_t> zip_members(std::span<const MemberSource> members) {
  std::vector<ZipMemberInput> inputs;
  inputs.reserve(members.size());
  for (const MemberSource& m : members) {
    if (const auto defect = member_name_defect(m.name))
      throw std::invalid_argument("write_npz: the member name " + printable(m.name) + " " +
                                  *defect);
    inputs.push_back({.name = m.name, .head = m.head, .body = m.body});
  }
  return write_zip(
      inputs, {.cancelled = g_write_cancelled.load(), .deflate_from_bytes = kLogDeflateFromBytes});
}

/// The zip archive of `bytes`, opened read-only with its consistency checked.
std::unique_ptr<zip_t, ZipDiscard> open_archive(std::span<const std::uint8_t> bytes,
                                                const std::string& name) {
  if (bytes.empty()) throw LogFormatError(name, "", "empty file, not a zip archive");
  zip_error_t err;
  zip_error_init(&err);
  std::unique_ptr<zip_source_t, ZipSourceFree> source(
      zip_source_buffer_create(bytes.data(), bytes.size(), 0, &err));
  if (!source) throw LogFormatError(name, "", "cannot read the archive: " + take_message(err));
  zip_t* raw = zip_open_from_source(source.get(), ZIP_RDONLY | ZIP_CHECKCONS, &err);
  if (!raw) {
    const int code = zip_error_code_zip(&err);
    const std::string why = " (libzip: " + take_message(err) + ")";
    switch (code) {
      case ZIP_ER_NOZIP:
        throw LogFormatError(name, "", "not a zip archive" + why);
      case ZIP_ER_EXISTS:
        throw LogFormatError(name, "", "two members have the same name" + why);
      case ZIP_ER_INCONS:
        throw LogFormatError(name, "", "corrupt zip archive" + why);
      default:
        throw LogFormatError(name, "", "cannot read the zip archive" + why);
    }
  }
  zip_error_fini(&err);
  (void)source.release();  // the archive owns it now
  return std::unique_ptr<zip_t, ZipDiscard>(raw);
}

/// A zip entry as its directory describes it, before any of it is inflated.
struct ZipEntry {
  zip_uint64_t index;
  std::string name;
  zip_uint64_t size;  ///< the declared uncompressed size (zip64 sizes included)
};

/// The entries of the archive, their declared sizes summed and checked against the limit.
std::vector<ZipEntry> list_entries(zip_t* archive, const std::string& name) {
  std::vector<ZipEntry> entries;
  const zip_int64_t count = zip_get_num_entries(archive, 0);
  zip_uint64_t total = 0;
  for (zip_int64_t e = 0; e < count; ++e) {
    const auto index = static_cast<zip_uint64_t>(e);
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat_index(archive, index, 0, &st) != 0 || !(st.valid & ZIP_STAT_NAME) || !st.name ||
        !(st.valid & ZIP_STAT_SIZE))
      throw LogFormatError(
          name, "", "cannot read zip entry " + std::to_string(e) + ": " + zip_strerror(archive));
    ZipEntry entry{.index = index, .name = st.name, .size = st.size};
    if (const auto defect = member_name_defect(entry.name))
      throw LogFormatError(name, "", "member name " + printable(entry.name) + " " + *defect);
    if (entry.size > log_data_cap() - total)
      throw LogFormatError(
          name, entry.name,
          "the zip entry declares " + std::to_string(entry.size) +
              " bytes uncompressed, which makes " + std::to_string(total + entry.size) +
              " bytes with the members before it, more than the " + std::to_string(log_data_cap()) +
              " bytes a log may hold" + raise_hint("--max-log-gib"));
    total += entry.size;
    entries.push_back(std::move(entry));
  }
  return entries;
}

/// Inflates `file` into `out` until it holds `size` bytes or the member ends, `chunk` bytes at
/// a time.
void inflate_until(zip_file_t* file, std::vector<std::uint8_t>& out, std::size_t size,
                   std::vector<std::uint8_t>& chunk, const std::string& name,
                   const std::string& member) {
  while (out.size() < size) {
    const std::size_t want = std::min(chunk.size(), size - out.size());
    const zip_int64_t got = zip_fread(file, chunk.data(), want);
    if (got < 0)
      throw LogFormatError(name, member,
                           std::string("corrupt member (libzip: ") + zip_file_strerror(file) + ")");
    if (got == 0) return;
    out.insert(out.end(), chunk.begin(), chunk.begin() + got);
  }
}

[[noreturn]] void truncated_member(const Member& m, std::size_t declared, const std::string& name) {
  throw LogFormatError(name, m.name,
                       "truncated member: " + std::to_string(m.bytes.size()) + " of " +
                           std::to_string(declared) + " bytes");
}

/// One member, inflated with a bounded buffer: first its NPY header, which must describe data
/// of the size the zip entry declares and within the limit; then the data, up to the declared
/// size and no further. A member whose header a decoder would refuse (not NPY, another dtype)
/// keeps only its prefix and header bytes: the decoders' message comes from those alone.
Member read_member(zip_t* archive, const ZipEntry& entry, std::vector<std::uint8_t>& chunk,
                   const std::string& name) {
  std::unique_ptr<zip_file_t, ZipFileClose> file(zip_fopen_index(archive, entry.index, 0));
  if (!file)
    throw LogFormatError(name, entry.name,
                         std::string("cannot open member: ") + zip_strerror(archive));
  Member m{entry.name, {}};
  const auto size = static_cast<std::size_t>(entry.size);  // <= kMaxLogDataBytes
  // The NPY prefix (magic, version, header length), then the header it announces.
  std::size_t prefix = std::min(size, kNpyPrefixBytes);
  inflate_until(file.get(), m.bytes, prefix, chunk, name, m.name);
  if (m.bytes.size() == kNpyPrefixBytes && std::memcmp(m.bytes.data(), "\x93NUMPY", 6) == 0) {
    prefix =
        std::min(size, kNpyPrefixBytes + (std::size_t{m.bytes[8]} | std::size_t{m.bytes[9]} << 8));
    inflate_until(file.get(), m.bytes, prefix, chunk, name, m.name);
  }
  if (m.bytes.size() != prefix) truncated_member(m, size, name);
  NpyHeader header;
  try {
    header = decode_npy_header(m.bytes, name, m.name);
  } catch (const LogFormatError&) {
    return m;
  }
  const std::optional<std::size_t> data = npy_data_bytes(header);
  if (!data) return m;
  if (*data > log_data_cap() - header.data_offset)
    throw LogFormatError(
        name, m.name,
        "its header describes " + std::to_string(*data) + " bytes of data (dtype '" + header.descr +
            "', shape " + shape_to_string(header.shape) + "), more than the " +
            std::to_string(log_data_cap()) + " bytes a log may hold" + raise_hint("--max-log-gib"));
  check_npy_data_size(header, size, name, m.name);
  m.bytes.reserve(size);
  inflate_until(file.get(), m.bytes, size, chunk, name, m.name);
  if (m.bytes.size() != size) truncated_member(m, size, name);
  std::uint8_t past_end = 0;
  const zip_int64_t more = zip_fread(file.get(), &past_end, 1);
  if (more < 0)
    throw LogFormatError(
        name, m.name,
        std::string("corrupt member (libzip: ") + zip_file_strerror(file.get()) + ")");
  if (more > 0)
    throw LogFormatError(name, m.name, "corrupt member: more data than its zip entry says");
  return m;
}

std::vector<Member> unzip_members(std::span<const std::uint8_t> bytes, const std::string& name) {
  const std::unique_ptr<zip_t, ZipDiscard> archive = open_archive(bytes, name);
  const std::vector<ZipEntry> entries = list_entries(archive.get(), name);
  std::vector<Member> members;
  std::vector<std::uint8_t> chunk(kReadChunk);
  for (const ZipEntry& entry : entries)
    members.push_back(read_member(archive.get(), entry, chunk, name));
  return members;
}

// ---------------------------------------------------------------------------------------------
// Metadata: StateLog → tree

bool is_section(const MetaValue& v) {
  return v.is_table() || (v.is_array() && !v.array().empty() &&
                          std::all_of(v.array().begin(), v.array().end(),
                                      [](const MetaValue& e) { return e.is_table(); }));
}

/// Adds `extra` into `target`: tables that exist on both sides merge; a new plain key goes before
/// the first sub-table of `target` (so it stays under the table's header), a new table at the end.
void merge_into(Table& target, const Table& extra, const std::string& where) {
  for (const auto& entry : extra) {
    const std::string& key = entry.first;
    const MetaValue& value = entry.second;
    const std::string path = where.empty() ? key : where + "." + key;
    auto it =
        std::find_if(target.begin(), target.end(), [&](const auto& kv) { return kv.first == key; });
    if (it != target.end()) {
      if (!it->second.is_table() || !value.is_table())
        throw std::invalid_argument("StateLog::unknown: '" + path +
                                    "' collides with metadata the writer sets");
      merge_into(it->second.table(), value.table(), path);
    } else if (is_section(value)) {
      target.emplace_back(key, value);
    } else {
      const auto first_section = std::find_if(target.begin(), target.end(),
                                              [](const auto& kv) { return is_section(kv.second); });
      target.insert(first_section, {key, value});
    }
  }
}

MetaValue string_array(const std::vector<std::string>& items) {
  Array a;
  for (const std::string& s : items)
    a.emplace_back(s);
  return a;
}

// ---------------------------------------------------------------------------------------------
// Metadata: tree → StateLog

const char* kind_of(const MetaValue& v) {
  switch (v.value.index()) {
    case 0:
      return "a boolean";
    case 1:
      return "an integer";
    case 2:
      return "a float";
    case 3:
      return "a string";
    case 4:
      return "an array";
    default:
      return "a table";
  }
}

/// Reads the metadata tree, throwing LogFormatError("<file>: __meta__.npy: <path>: …").
class MetaReader {
 public:
  explicit MetaReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw LogFormatError(file_, kMetaMember, path.empty() ? what : path + ": " + what);
  }
  double number(const MetaValue& v, const std::string& path) const {
    if (const auto* i = std::get_if<std::int64_t>(&v.value)) return static_cast<double>(*i);
    if (const auto* d = std::get_if<double>(&v.value)) return *d;
    fail(path, std::string("expected a number, got ") + kind_of(v));
  }
  const std::string& string(const MetaValue& v, const std::string& path) const {
    if (const auto* s = std::get_if<std::string>(&v.value)) return *s;
    fail(path, std::string("expected a string, got ") + kind_of(v));
  }
  const Table& table(const MetaValue& v, const std::string& path) const {
    if (v.is_table()) return v.table();
    fail(path, std::string("expected a table, got ") + kind_of(v));
  }
  std::vector<std::string> strings(const MetaValue& v, const std::string& path) const {
    if (!v.is_array()) fail(path, std::string("expected an array of strings, got ") + kind_of(v));
    std::vector<std::string> out;
    for (std::size_t i = 0; i < v.array().size(); ++i)
      out.push_back(string(v.array()[i], path + "[" + std::to_string(i) + "]"));
    return out;
  }

 private:
  std::string file_;
};

/// The description of a channel read from [channels.<name>].
struct Description {
  std::string unit, label;
  std::vector<std::string> columns;
  bool used{false};
};

/// gravity = [extra.run] grav_vec, zero when the log records none; a malformed [extra.run]
/// fails as the rest of the metadata does.
Eigen::Vector2d run_gravity(const MetaReader& r, const MetaValue& extra) {
  try {
    const std::optional<RunRecord> run = read_run_record(extra);
    return run && run->gravity ? *run->gravity : Eigen::Vector2d::Zero();
  } catch (const InputError& e) {
    r.fail(e.key_path(), e.message());
  }
}

ArmModel read_skeleton(const MetaReader& r, const Table& skeleton, const Eigen::Vector2d& gravity,
                       Table& unknown) {
  double base_length = 0.0;
  std::vector<Link> links;
  bool have_links = false;
  for (const auto& [key, value] : skeleton) {
    if (key == "base_length") {
      base_length = r.number(value, "skeleton.base_length");
    } else if (key == "links") {
      have_links = true;
      if (!value.is_array())
        r.fail("skeleton.links", std::string("expected an array of tables, got ") + kind_of(value));
      for (std::size_t i = 0; i < value.array().size(); ++i) {
        const std::string path = "skeleton.links[" + std::to_string(i) + "]";
        const Table& t = r.table(value.array()[i], path);
        for (const auto& entry : t) {
          const std::string& k = entry.first;
          if (std::find_if(std::begin(kLinkKeys), std::end(kLinkKeys),
                           [&](const char* known) { return k == known; }) == std::end(kLinkKeys))
            r.fail(path + "." + k,
                   "unknown key; expected one of length, m, i, rgx, rgy, qmin, qmax");
        }
        double f[7];
        for (int k = 0; k < 7; ++k) {
          const MetaValue* v = value.array()[i].find(kLinkKeys[k]);
          if (!v) r.fail(path + "." + kLinkKeys[k], "missing required key");
          f[k] = r.number(*v, path + "." + kLinkKeys[k]);
        }
        links.push_back(Link{f[0], f[1], f[2], {f[3], f[4]}, f[5], f[6]});
      }
    } else {
      unknown.emplace_back(key, value);
    }
  }
  if (!have_links) r.fail("skeleton", "missing required key 'links'");
  try {
    return ArmModel(base_length, std::move(links), gravity);
  } catch (const std::invalid_argument& e) {
    r.fail("skeleton", e.what());
  }
}

}  // namespace

std::vector<std::uint8_t> write_npz(std::span<const NpzMember> members) {
  std::vector<MemberSource> sources;
  for (const NpzMember& m : members)
    sources.push_back({.name = m.name, .head = {}, .body = m.bytes});
  return zip_members(sources);
}

std::vector<NpzMember> read_npz(std::span<const std::uint8_t> bytes, const std::string& name) {
  return unzip_members(bytes, name);
}

MetaValue state_log_meta(const StateLog& log, const std::string& created_at) {
  if (!log.extra.is_table()) throw std::invalid_argument("StateLog::extra must be a table");
  if (!log.unknown.is_table()) throw std::invalid_argument("StateLog::unknown must be a table");
  MetaValue root;
  root["schema_version"] = MetaValue(kSchemaVersion);
  root["created_at"] = created_at;
  root["producer"] = log.producer;
  if (log.arm) {
    MetaValue& skeleton = root["skeleton"];
    skeleton["base_length"] = log.arm->base_length();
    Array links;
    for (const Link& l : log.arm->links()) {
      links.push_back(Table{{"length", l.length},
                            {"m", l.mass},
                            {"i", l.inertia},
                            {"rgx", l.com.x()},
                            {"rgy", l.com.y()},
                            {"qmin", l.q_min},
                            {"qmax", l.q_max}});
    }
    skeleton["links"] = std::move(links);
  }
  Table channels;
  for (const ChannelInfo& c : log.channels()) {
    if (c.unit.empty() && c.label.empty() && c.columns.empty()) continue;
    channels.emplace_back(
        c.name, Table{{"unit", c.unit}, {"label", c.label}, {"columns", string_array(c.columns)}});
  }
  if (!channels.empty()) root["channels"] = std::move(channels);
  if (!log.extra.table().empty()) root["extra"] = log.extra;
  merge_into(root.table(), log.unknown.table(), "");
  return root;
}

namespace {

/// The NPY member NAME.npy of `data` with `shape`: the header, and the doubles in place (on a
/// little-endian machine; elsewhere encoded into the head).
MemberSource array_member(const std::string& name, std::span<const double> data,
                          const std::vector<std::size_t>& shape) {
  if constexpr (std::endian::native == std::endian::little) {
    return {.name = name + kSuffix,
            .head = npy_float64_header(shape, data.size()),
            .body = data.empty() ? std::span<const std::uint8_t>()
                                 : std::span(reinterpret_cast<const std::uint8_t*>(data.data()),
                                             data.size_bytes())};
  } else {
    return {.name = name + kSuffix, .head = encode_npy(data, shape)};
  }
}

/// Throws std::invalid_argument for a channel the writer cannot store.
void check_writable(const StateLog& log, std::size_t c) {
  const ChannelInfo& info = log.channels()[c];
  if (const auto defect = member_name_defect(info.name + kSuffix))
    throw std::invalid_argument("write_state_log: the channel name " + printable(info.name) + " " +
                                *defect);
  const std::size_t frames = log.frames();
  const auto width = static_cast<std::size_t>(std::max(info.width, 1));
  const std::size_t values = log.raw(static_cast<int>(c)).size();
  if (values != frames * width)
    throw std::invalid_argument("write_state_log: channel '" + info.name + "' has " +
                                std::to_string(values) + " values, expected " +
                                std::to_string(frames * width) + " (" + std::to_string(frames) +
                                " samples x " + std::to_string(width) + ")");
}

}  // namespace

std::vector<std::uint8_t> write_state_log_bytes(const StateLog& log) {
  const std::size_t frames = log.frames();
  std::vector<MemberSource> members;
  members.push_back(array_member(kTime, log.time(), {frames}));
  for (std::size_t c = 0; c < log.channels().size(); ++c) {
    check_writable(log, c);
    const ChannelInfo& info = log.channels()[c];
    const std::vector<std::size_t> shape =
        info.width == 0 ? std::vector{frames}
                        : std::vector{frames, static_cast<std::size_t>(info.width)};
    members.push_back(array_member(info.name, log.raw(static_cast<int>(c)), shape));
  }
  const std::string created_at = log.created_at.empty() ? utc_timestamp_now() : log.created_at;
  members.push_back({.name = kMetaMember,
                     .head = encode_npy_string(meta_to_toml(state_log_meta(log, created_at)))});
  return zip_members(members);
}

void set_log_write_cancel_check(bool (*cancelled)()) {
  g_write_cancelled.store(cancelled);
}

void write_state_log(const StateLog& log, const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = write_state_log_bytes(log);
  write_file_atomically(path, bytes, "state log");
}

void write_state_log(const StateLog& log, std::ostream& out) {
  const std::vector<std::uint8_t> bytes = write_state_log_bytes(log);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::ios_base::failure("write_state_log: the output stream failed");
}

namespace {

/// The members of an archive by role: time, metadata, channels (in archive order).
struct ArchiveMembers {
  const Member* time{nullptr};
  const Member* meta{nullptr};
  std::vector<std::pair<std::string, const Member*>> channels;
};

ArchiveMembers classify_members(const std::vector<Member>& members, const std::string& name) {
  ArchiveMembers out;
  std::string listing;
  std::set<std::string> seen;
  for (const Member& m : members) {
    listing += (listing.empty() ? "" : ", ") + m.name;
    const std::size_t suffix = std::strlen(kSuffix);
    if (m.name.size() <= suffix || m.name.compare(m.name.size() - suffix, suffix, kSuffix) != 0)
      throw LogFormatError(name, m.name,
                           "unexpected member (a StateLog holds only NAME.npy arrays)");
    const std::string stem = m.name.substr(0, m.name.size() - suffix);
    if (!seen.insert(m.name).second) throw LogFormatError(name, m.name, "duplicate member");
    if (stem == kTime) {
      out.time = &m;
    } else if (stem == kMeta) {
      out.meta = &m;
    } else {
      out.channels.emplace_back(stem, &m);
    }
  }
  if (listing.empty()) listing = "none";
  if (!out.time)
    throw LogFormatError(name, "", "missing member time.npy (members: " + listing + ")");
  if (!out.meta)
    throw LogFormatError(name, "", "missing member __meta__.npy (members: " + listing + ")");
  return out;
}

/// The time member: a vector of N frame times.
NpyArray decode_time(const Member& member, const std::string& name) {
  NpyArray time = decode_npy(member.bytes, name, member.name);
  if (time.shape.size() != 1)
    throw LogFormatError(name, member.name,
                         "expected shape (N,), got " + shape_to_string(time.shape));
  return time;
}

/// The metadata member's TOML text, parsed.
MetaValue decode_meta(const Member& member, const std::string& name) {
  const std::string text = decode_npy_string(member.bytes, name, kMetaMember);
  try {
    check_toml_depth(text, kMetaMember);
  } catch (const InputError& e) {
    throw LogFormatError(name, kMetaMember,
                         "metadata at line " + std::to_string(e.line()) + ", column " +
                             std::to_string(e.column()) + ": " + e.message());
  }
  try {
    return meta_from_toml(text, kMetaMember);
  } catch (const InputError& e) {
    throw LogFormatError(name, kMetaMember,
                         "TOML syntax error at line " + std::to_string(e.line()) + ", column " +
                             std::to_string(e.column()) + ": " + e.message());
  }
}

/// [channels]: each channel's description; keys this program does not read go to `unknown`.
std::vector<std::pair<std::string, Description>> read_descriptions(const MetaReader& r,
                                                                   const MetaValue& value,
                                                                   Table& unknown) {
  std::vector<std::pair<std::string, Description>> out;
  Table unknown_channels;
  for (const auto& [channel, d] : r.table(value, "channels")) {
    const std::string path = "channels." + channel;
    if (channel == kTime || channel == kMeta) {
      // Not channels of a StateLog: kept as they are.
      unknown_channels.emplace_back(channel, d);
      continue;
    }
    Description desc;
    Table unknown_keys;
    for (const auto& [k, v] : r.table(d, path)) {
      if (k == "unit") {
        desc.unit = r.string(v, path + ".unit");
      } else if (k == "label") {
        desc.label = r.string(v, path + ".label");
      } else if (k == "columns") {
        desc.columns = r.strings(v, path + ".columns");
      } else {
        unknown_keys.emplace_back(k, v);
      }
    }
    out.emplace_back(channel, std::move(desc));
    if (!unknown_keys.empty()) unknown_channels.emplace_back(channel, std::move(unknown_keys));
  }
  if (!unknown_channels.empty()) unknown.emplace_back("channels", std::move(unknown_channels));
  return out;
}

/// [skeleton]: the arm when it describes one; its other keys go to `unknown` at `at`.
void read_log_skeleton(const MetaReader& r, const MetaValue& skeleton, StateLog& log,
                       std::size_t at) {
  Table unknown_keys;
  const Table& t = skeleton.table();
  const bool describes_arm = skeleton.find("links") || skeleton.find("base_length");
  if (describes_arm) {
    log.arm = read_skeleton(r, t, run_gravity(r, log.extra), unknown_keys);
  } else {
    unknown_keys = t;
  }
  Table& unknown = log.unknown.table();
  if (!unknown_keys.empty())
    unknown.insert(unknown.begin() + static_cast<std::ptrdiff_t>(at),
                   {"skeleton", MetaValue(std::move(unknown_keys))});
}

/// The metadata into `log` (extra, version, created_at, producer, skeleton, unknown keys);
/// returns the channel descriptions.
std::vector<std::pair<std::string, Description>> read_meta(const MetaReader& r,
                                                           const MetaValue& meta, StateLog& log) {
  Table& unknown = log.unknown.table();
  std::vector<std::pair<std::string, Description>> descriptions;
  const MetaValue* skeleton = nullptr;
  std::size_t skeleton_at = 0;  // where [skeleton]'s unknown keys go among `unknown`
  bool have_version = false;
  if (const MetaValue* extra = meta.find("extra")) {
    r.table(*extra, "extra");
    log.extra = *extra;
  }
  for (const auto& [key, value] : meta.table()) {
    if (key == "schema_version") {
      const auto* v = std::get_if<std::int64_t>(&value.value);
      if (!v) r.fail(key, std::string("expected the integer 1, got ") + kind_of(value));
      if (*v != kSchemaVersion)
        r.fail(key, "unsupported version " + std::to_string(*v) + " (this program reads 1)");
      have_version = true;
    } else if (key == "created_at") {
      log.created_at = r.string(value, key);
    } else if (key == "producer") {
      log.producer = r.string(value, key);
    } else if (key == "skeleton") {
      r.table(value, key);
      skeleton = &value;
      skeleton_at = unknown.size();
    } else if (key == "channels") {
      descriptions = read_descriptions(r, value, unknown);
    } else if (key != "extra") {
      unknown.emplace_back(key, value);
    }
  }
  if (!have_version) r.fail("schema_version", "missing required key (expected 1)");
  if (skeleton) read_log_skeleton(r, *skeleton, log, skeleton_at);
  return descriptions;
}

/// The width of a channel member of `frames` rows: 0 for (N,), k for (N, k).
int channel_width(const NpyArray& a, const Member& member, const std::string& name,
                  std::size_t frames, const std::string& time_name) {
  int width = 0;
  if (a.shape.size() == 2) {
    if (a.shape[1] == 0 || a.shape[1] > static_cast<std::size_t>(INT_MAX))
      throw LogFormatError(
          name, member.name,
          "shape " + shape_to_string(a.shape) + " has an unusable number of columns");
    width = static_cast<int>(a.shape[1]);
  } else if (a.shape.size() != 1) {
    throw LogFormatError(name, member.name,
                         "expected shape (N,) or (N, k), got " + shape_to_string(a.shape));
  }
  if (a.shape[0] != frames)
    throw LogFormatError(name, member.name,
                         std::to_string(a.shape[0]) + " rows but " + time_name + " has " +
                             std::to_string(frames) + " samples");
  return width;
}

/// The channel members into `log`, described by `descriptions` (each must be used); returns
/// their data in channel order.
std::vector<std::vector<double>> read_channels(
    const ArchiveMembers& members, std::vector<std::pair<std::string, Description>>& descriptions,
    const MetaReader& r, const std::string& name, std::size_t frames, StateLog& log) {
  std::vector<std::vector<double>> data;
  for (const auto& [channel, member] : members.channels) {
    NpyArray a = decode_npy(member->bytes, name, member->name);
    const int width = channel_width(a, *member, name, frames, members.time->name);
    ChannelInfo info{channel, width, "", "", {}};
    for (auto& [described, d] : descriptions) {
      if (described != channel) continue;
      info.unit = d.unit;
      info.label = d.label;
      info.columns = d.columns;
      d.used = true;
    }
    try {
      log.add_channel(std::move(info));
    } catch (const std::invalid_argument& e) {
      throw LogFormatError(name, member->name, e.what());
    }
    data.push_back(std::move(a.data));
  }
  for (const auto& [described, d] : descriptions) {
    if (!d.used)
      r.fail("channels." + described,
             "describes a channel the archive does not have (no member " + described + ".npy)");
  }
  return data;
}

}  // namespace

StateLog read_state_log_bytes(std::span<const std::uint8_t> bytes, std::string name) {
  const std::vector<Member> unzipped = unzip_members(bytes, name);
  const ArchiveMembers members = classify_members(unzipped, name);
  NpyArray time = decode_time(*members.time, name);
  const std::size_t frames = time.shape[0];
  const MetaValue meta = decode_meta(*members.meta, name);
  const MetaReader r(name);
  StateLog log;
  std::vector<std::pair<std::string, Description>> descriptions = read_meta(r, meta, log);
  std::vector<std::vector<double>> data =
      read_channels(members, descriptions, r, name, frames, log);
  log.set_time(std::move(time.data));
  for (std::size_t c = 0; c < data.size(); ++c)
    log.set_raw(static_cast<int>(c), std::move(data[c]));
  return log;
}

StateLog read_state_log(const std::filesystem::path& path) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = read_input_file(path, kMaxLogInputBytes, "log");
  } catch (const InputError& e) {
    throw LogFormatError(path.string(), "", e.message());
  }
  return read_state_log_bytes(bytes, path.string());
}

std::string utc_timestamp_now() {
  using namespace std::chrono;
  const auto us = duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
  const std::time_t secs = static_cast<std::time_t>(us / 1000000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%06lld+00:00", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec,
                static_cast<long long>(us % 1000000));
  return buf;
}

}  // namespace skelarm::io
