// libFuzzer target for the .sklog.npz reader: skelarm::io::read_state_log_bytes.
//
// Contract checked: every input either reads as a StateLog or throws LogFormatError (the one
// documented exception). Anything else escaping (std::invalid_argument, std::out_of_range, a
// std::bad_alloc on an input of a few KB, ...), a sanitizer report or a hang is a finding.
//
// Oracles for inputs that read:
//  - round trip: the log written back with write_state_log_bytes reads again into the same log
//    (arrays bit for bit; metadata tables compared by key, without the empty tables the writer
//    documents it omits), and write∘read is then a fixed point (the same bytes again);
//  - the CSV and JSON exports (log_export.hpp) do not throw, the CSV has a header and one
//    record per frame, all with the same number of fields, and the JSON parses.
//
// A zip archive hides its members behind deflate and CRCs, so plain byte mutations rarely get
// past unzipping. LLVMFuzzerCustomMutator therefore mutates the members (NPY headers, data,
// the __meta__ TOML text, names, order) and zips them again, so the corpus stays made of real
// .sklog.npz files and every reproducer is one (skelarm can read it with read_state_log).
//
// Built with -DSKELARM_NPZ_WRITE_SEEDS instead, this file is a program writing the seed corpus
// (corpus/npz/) with skelarm's own writer: skelarm_npz_seeds <folder>.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/io/log_export.hpp"
#include "engine/io/npy.hpp"
#include "engine/io/statelog_file.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/sim/meta.hpp"
#include "engine/sim/state_log.hpp"
#include "fuzz_oracles.hpp"

namespace {

using skelarm::MetaValue;
using skelarm::StateLog;
using skelarm::io::LogFormatError;
using skelarm::io::NpzMember;
using Bytes = std::vector<std::uint8_t>;
using Table = MetaValue::Table;
using Array = MetaValue::Array;

using namespace skelarm_fuzz;  // NOLINT: the shared oracles

#ifndef SKELARM_NPZ_WRITE_SEEDS

// ---------------------------------------------------------------------------------------------
// Structure-aware mutation

extern "C" size_t LLVMFuzzerMutate(std::uint8_t* data, size_t size, size_t max_size);

/// Bytes mutated by libFuzzer's own mutators, allowed to grow by up to `grow` bytes.
void mutate_bytes(Bytes& b, std::size_t grow) {
  const std::size_t size = b.size();
  b.resize(size + grow + 1);
  b.resize(LLVMFuzzerMutate(b.data(), size, b.size()));
}

void mutate_string(std::string& s, std::size_t grow) {
  Bytes b(s.begin(), s.end());
  mutate_bytes(b, grow);
  s.assign(b.begin(), b.end());
}

/// Fragments of valid metadata (spec/statelog-format.md) to splice into __meta__ text.
constexpr std::array<std::string_view, 22> kMetaSnippets = {
    "schema_version = 1\n",
    "schema_version = 2\n",
    "created_at = \"2026-12-13T15:06:33.252407+00:00\"\n",
    "created_at = 1979-05-27T07:32:00Z\n",
    "producer = \"ComputedTorque\"\n",
    "[skeleton]\nbase_length = 0.25\n",
    "[[skeleton.links]]\nlength = 1.0\nm = 1.0\ni = 0.1\nrgx = 0.5\nrgy = 0.0\n"
    "qmin = -3.141592653589793\nqmax = 3.141592653589793\n",
    "[[skeleton.links]]\nlength = 0.0\nm = -1\ni = nan\nrgx = inf\nrgy = -0.0\nqmin = 1\n"
    "qmax = -1\n",
    "links = []\n",
    "[channels.q]\nunit = \"rad\"\nlabel = \"joint angle\"\ncolumns = [\"j1\", \"j2\"]\n",
    "[channels.e]\nunit = \"\"\nlabel = \"\"\ncolumns = []\n",
    "[channels.time]\nunit = \"s\"\n",
    "[extra.run]\ngrav_vec = [0.0, -9.81]\ndt = 0.002\n",
    "[extra.run]\ngrav_vec = [nan, 1]\n",
    "[extra]\nsource_config = { a = {}, b = [{}] }\n",
    "[extra.source_config.task.target]\npos = [0.55, 1.21]\n",
    "[[future.list]]\nk = \"v\"\n",
    "future_flag = true\n",
    "\"quoted key\" = 'literal'\n",
    "a.b.c = [1, 2.5, \"s\", [true], {x = 1}]\n",
    "[future]\nt = 07:32:00\nd = 1979-05-27\n",
    "big = 9223372036854775807\n",
};

/// Mutate the TOML text of a metadata member: byte mutations, or lines spliced in, dropped or
/// repeated.
void mutate_meta_text(std::string& text, std::minstd_rand& rng) {
  std::vector<std::size_t> starts{0};
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') starts.push_back(i + 1);
  const std::size_t at = starts[rng() % starts.size()];
  const std::size_t end = std::min(text.find('\n', at), text.size());
  switch (rng() % 5) {
    case 0:
      text.insert(at, kMetaSnippets[rng() % kMetaSnippets.size()]);
      break;
    case 1:
      text.erase(at, end + 1 - at);
      break;
    case 2:
      text.insert(at, text.substr(at, end + 1 - at));
      break;
    default:
      mutate_string(text, 64);
      break;
  }
}

/// Mutate the header dict of an NPY member (dtype, order, shape), keeping its data.
bool mutate_npy_header(Bytes& member, std::minstd_rand& rng) {
  if (member.size() < 10) return false;
  const std::size_t len = member[8] | (static_cast<std::size_t>(member[9]) << 8);
  if (10 + len > member.size()) return false;
  std::string header(member.begin() + 10, member.begin() + 10 + static_cast<std::ptrdiff_t>(len));
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 10> kSwaps = {{
      {"<f8", "<f4"},
      {"<f8", ">f8"},
      {"<f8", "|u1"},
      {"False", "True"},
      {",)", ", 0)"},
      {",)", ", 1)"},
      {"()", "(0,)"},
      {"(", "(18446744073709551615, "},
      {"<U", "<f"},
      {"<U", ">U"},
  }};
  const auto& [from, to] = kSwaps[rng() % kSwaps.size()];
  if (const std::size_t at = header.find(from); at != std::string::npos && rng() % 2)
    header.replace(at, from.size(), to);
  else
    mutate_string(header, 16);
  if (header.size() > 0xffff) return false;
  Bytes out(member.begin(), member.begin() + 8);
  out.push_back(static_cast<std::uint8_t>(header.size() & 0xff));
  out.push_back(static_cast<std::uint8_t>(header.size() >> 8));
  out.insert(out.end(), header.begin(), header.end());
  out.insert(out.end(), member.begin() + 10 + static_cast<std::ptrdiff_t>(len), member.end());
  member = std::move(out);
  return true;
}

void mutate_members(std::vector<NpzMember>& members, std::minstd_rand& rng) {
  NpzMember& m = members[rng() % members.size()];
  switch (rng() % 10) {
    case 0:
    case 1:
    case 2: {  // The metadata as text, when the member is a string.
      std::string text;
      try {
        text = skelarm::io::decode_npy_string(m.bytes, "mutator", m.name);
      } catch (const std::exception&) {
        mutate_bytes(m.bytes, 64);
        return;
      }
      mutate_meta_text(text, rng);
      try {
        m.bytes = skelarm::io::encode_npy_string(text);
      } catch (const std::invalid_argument&) {  // not UTF-8 any more
        mutate_bytes(m.bytes, 64);
      }
      return;
    }
    case 3:
    case 4:
      if (!mutate_npy_header(m.bytes, rng)) mutate_bytes(m.bytes, 64);
      return;
    case 5:
      mutate_bytes(m.bytes, 64);
      return;
    case 6: {  // Rename: to a member that matters, another member's name, or mutated bytes.
      static constexpr std::array<std::string_view, 6> kNames = {
          "time.npy", "__meta__.npy", "q.npy", "time", ".npy", "a/b.npy"};
      if (rng() % 3 == 0)
        m.name = kNames[rng() % kNames.size()];
      else if (rng() % 2)
        m.name = members[rng() % members.size()].name;
      else
        mutate_string(m.name, 8);
      return;
    }
    case 7:
      if (members.size() > 1)
        members.erase(members.begin() + static_cast<std::ptrdiff_t>(rng() % members.size()));
      return;
    case 8: {  // Another channel from an existing member.
      NpzMember copy = m;
      copy.name = "c" + std::to_string(rng() % 4) + ".npy";
      members.insert(members.begin() + static_cast<std::ptrdiff_t>(rng() % (members.size() + 1)),
                     std::move(copy));
      return;
    }
    default:
      std::swap(m, members[rng() % members.size()]);
      return;
  }
}

}  // namespace

extern "C" size_t LLVMFuzzerCustomMutator(std::uint8_t* data, size_t size, size_t max_size,
                                          unsigned int seed) {
  std::minstd_rand rng(seed);
  if (rng() % 8 != 0) {
    try {
      std::vector<NpzMember> members = skelarm::io::read_npz({data, size}, "mutator");
      if (!members.empty()) {
        for (unsigned n = 1 + rng() % 2; n > 0; --n)
          mutate_members(members, rng);
        const Bytes out = skelarm::io::write_npz(members);
        if (out.size() <= max_size) {
          std::memcpy(data, out.data(), out.size());
          return out.size();
        }
      }
    } catch (const std::exception&) {
      // Not an archive the writer reproduces: mutate the raw bytes instead.
    }
  }
  return LLVMFuzzerMutate(data, size, max_size);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  StateLog log;
  try {
    log = skelarm::io::read_state_log_bytes(bytes, "fuzz.sklog.npz");
  } catch (const LogFormatError&) {
    return 0;  // the documented rejection
  }
  // Everything below must succeed for a log that was read: exceptions escape as findings.
  const Bytes written = skelarm::io::write_state_log_bytes(log);
  const StateLog again = skelarm::io::read_state_log_bytes(written, "written.sklog.npz");
  check_same_log(log, again);
  if (skelarm::io::write_state_log_bytes(again) != written)
    finding("write(read(write(log))) differs from write(log)");
  check_exports(log);
  return 0;
}

#else  // SKELARM_NPZ_WRITE_SEEDS

// ---------------------------------------------------------------------------------------------
// Seed corpus

constexpr char kCreatedAt[] = "2026-12-13T15:06:33.252407+00:00";

void save(const std::string& folder, const std::string& name, const Bytes& bytes) {
  const std::string path = folder + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size() || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::exit(1);
  }
  // A seed that reads must survive the fuzz oracle (the committed corpus runs clean).
  try {
    const StateLog log = skelarm::io::read_state_log_bytes(bytes, name);
    check_same_log(
        log, skelarm::io::read_state_log_bytes(skelarm::io::write_state_log_bytes(log), name));
    check_exports(log);
    std::printf("%-32s %6zu bytes  reads: %zu frames, %zu channels\n", name.c_str(), bytes.size(),
                log.frames(), log.channels().size());
  } catch (const LogFormatError& e) {
    std::printf("%-32s %6zu bytes  rejected: %s\n", name.c_str(), bytes.size(), e.what());
  }
}

skelarm::ArmModel arm(int dof) {
  std::vector<skelarm::Link> links;
  for (int i = 0; i < dof; ++i) {
    const double l = 1.0 - 0.2 * i;
    links.push_back({l, l, 0.1 * l, {0.5 * l, 0.01 * i}, -3.0 + 0.1 * i, 3.0 - 0.1 * i});
  }
  return skelarm::ArmModel(0.1 * (dof - 2), links, {0.0, -9.81});
}

/// The log of a short 2-link reach: q, qd, tau and the tip, with the run metadata.
StateLog reach_log() {
  StateLog log;
  log.arm = arm(2);
  log.producer = "ComputedTorque";
  log.created_at = kCreatedAt;
  const int q = log.add_channel({"q", 2, "rad", "joint angle", skelarm::joint_columns(2)});
  const int qd = log.add_channel({"qd", 2, "rad/s", "joint velocity", skelarm::joint_columns(2)});
  const int tau = log.add_channel({"tau", 2, "N*m", "joint torque", skelarm::joint_columns(2)});
  const int tip = log.add_channel({"tip", 2, "m", "endpoint", {"x", "y"}});
  for (int k = 0; k < 4; ++k) {
    log.begin_frame(0.002 * k);
    log.set(q, Eigen::Vector2d(0.6 + 0.01 * k, 1.0 - 0.02 * k));
    log.set(qd, Eigen::Vector2d(5.0 * k, -10.0 * k));
    log.set(tau, Eigen::Vector2d(1.5 - k, 0.25 * k));
    log.set(tip, Eigen::Vector2d(0.8 + 0.001 * k, 1.36 - 0.001 * k));
  }
  log.extra["source_config"]["task"] = Table{{"type", "reaching"}, {"duration", 2.0}};
  log.extra["source_config"]["task"]["target"] =
      Table{{"pos", Array{0.55, 1.21}}, {"tolerance", 0.02}};
  log.extra["run"] = Table{{"duration", 0.006},
                           {"dt", 0.002},
                           {"grav_vec", Array{0.0, -9.81}},
                           {"enforce_limits", true}};
  return log;
}

/// Everything else the format has: a 4-link arm with a base, a scalar, an (N, 1) and an
/// undescribed channel, awkward doubles, non-ASCII text, unknown metadata.
StateLog odd_log() {
  StateLog log;
  log.arm = arm(4);
  log.producer = "MPC \xe2\x80\x93 joint space";
  log.created_at = kCreatedAt;
  const int s = log.add_channel({"solve_time", 0, "s", "MPC solve time (\xc2\xb5s)", {}});
  const int one = log.add_channel({"single", 1, "", "one column", {"only"}});
  const int raw = log.add_channel({"raw", 3, "", "", {}});
  const double odd[] = {-0.0, 5e-324, 1e308, std::nan(""), -INFINITY, 0.1 + 0.2};
  for (int k = 0; k < 3; ++k) {
    log.begin_frame(0.5 * k);
    log.set(s, odd[k]);
    log.set(one, static_cast<double>(k));
    log.set(raw, Eigen::Vector3d(odd[k + 1], odd[k + 2], odd[k + 3]));
  }
  log.extra["run"] = Table{{"grav_vec", Array{0.0, -9.81}}};
  log.extra["provenance"] = Table{{"skelarm", "0.1.0"}, {"steps", 3}};
  log.unknown["future_flag"] = true;
  log.unknown["skeleton"]["colour"] = "grey";
  log.unknown["channels"]["raw"]["scale"] = 2.0;
  log.unknown["future"] = Table{{"a", 1}, {"list", Array{Table{{"k", "v"}}}}};
  return log;
}

Bytes npy_with(Bytes npy, const std::string& from, const std::string& to) {
  // Same-length replacement inside an NPY header (which pads with spaces).
  std::string s(npy.begin(), npy.end());
  const std::size_t at = s.find(from);
  if (at == std::string::npos || from.size() != to.size()) {
    std::fprintf(stderr, "seed patch '%s' not applicable\n", from.c_str());
    std::exit(1);
  }
  std::copy(to.begin(), to.end(), npy.begin() + static_cast<std::ptrdiff_t>(at));
  return npy;
}

Bytes replaced(std::vector<NpzMember> members, const std::string& name, Bytes bytes) {
  for (NpzMember& m : members)
    if (m.name == name) m.bytes = std::move(bytes);
  return skelarm::io::write_npz(members);
}

Bytes without(std::vector<NpzMember> members, const std::string& name) {
  std::erase_if(members, [&](const NpzMember& m) { return m.name == name; });
  return skelarm::io::write_npz(members);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <corpus folder>\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  using skelarm::io::encode_npy;
  using skelarm::io::encode_npy_string;
  using skelarm::io::write_state_log_bytes;

  StateLog empty;
  empty.created_at = kCreatedAt;
  const Bytes reach = write_state_log_bytes(reach_log());
  save(dir, "empty.sklog.npz", write_state_log_bytes(empty));
  save(dir, "reach.sklog.npz", reach);
  save(dir, "odd.sklog.npz", write_state_log_bytes(odd_log()));

  // Broken archives.
  save(dir, "truncated_half.sklog.npz", Bytes(reach.begin(), reach.begin() + reach.size() / 2));
  save(dir, "truncated_eocd.sklog.npz", Bytes(reach.begin(), reach.end() - 10));
  Bytes flipped = reach;
  flipped[14] ^= 0x5a;  // CRC-32 of the first local header
  save(dir, "bad_crc.sklog.npz", flipped);
  Bytes data_flipped = reach;
  data_flipped[60] ^= 0xff;  // inside the first member's deflate stream
  save(dir, "bad_deflate.sklog.npz", data_flipped);
  save(dir, "not_zip.sklog.npz", encode_npy_string("schema_version = 1\n"));

  // Well-formed archives with bad members.
  const std::vector<NpzMember> m = skelarm::io::read_npz(reach, "reach");
  auto member = [&](const std::string& name) {
    for (const NpzMember& x : m)
      if (x.name == name) return x.bytes;
    std::fprintf(stderr, "no member %s\n", name.c_str());
    std::exit(1);
  };
  const Bytes q = member("q.npy");
  save(dir, "no_meta.sklog.npz", without(m, "__meta__.npy"));
  save(dir, "no_time.sklog.npz", without(m, "time.npy"));
  std::vector<NpzMember> extra_member = m;
  extra_member.push_back({"README.txt", {'h', 'i', '\n'}});
  save(dir, "extra_member.sklog.npz", skelarm::io::write_npz(extra_member));
  save(dir, "meta_not_toml.sklog.npz",
       replaced(m, "__meta__.npy", encode_npy_string("schema_version = = 1\n[skeleton\n")));
  save(dir, "meta_version2.sklog.npz",
       replaced(m, "__meta__.npy", encode_npy_string("schema_version = 2\n")));
  save(dir, "meta_bad_link.sklog.npz",
       replaced(m, "__meta__.npy",
                encode_npy_string("schema_version = 1\n[skeleton]\nbase_length = 0.0\n"
                                  "[[skeleton.links]]\nlength = -1.0\nm = 1.0\ni = 0.1\n"
                                  "rgx = 0.5\nrgy = 0.0\nqmin = -3.0\nqmax = 3.0\n")));
  save(dir, "meta_ghost_channel.sklog.npz",
       replaced(m, "__meta__.npy",
                encode_npy_string("schema_version = 1\n[channels.ghost]\nunit = \"m\"\n")));
  save(dir, "meta_as_floats.sklog.npz",
       replaced(m, "__meta__.npy", encode_npy(std::vector{1.0}, std::vector<std::size_t>{1})));
  save(dir, "q_f4.sklog.npz", replaced(m, "q.npy", npy_with(q, "<f8", "<f4")));
  save(dir, "q_big_endian.sklog.npz", replaced(m, "q.npy", npy_with(q, "<f8", ">f8")));
  save(dir, "q_fortran.sklog.npz", replaced(m, "q.npy", npy_with(q, "False", "True ")));
  save(dir, "q_rows.sklog.npz", replaced(m, "q.npy", npy_with(q, "(4, 2)", "(2, 4)")));
  save(dir, "q_short.sklog.npz", replaced(m, "q.npy", Bytes(q.begin(), q.end() - 8)));
  save(dir, "q_3d.sklog.npz",
       replaced(m, "q.npy", encode_npy(std::vector(8, 0.5), std::vector<std::size_t>{4, 1, 2})));
  save(dir, "time_2d.sklog.npz",
       replaced(m, "time.npy", encode_npy(std::vector(4, 0.5), std::vector<std::size_t>{4, 1})));
  return 0;
}

#endif  // SKELARM_NPZ_WRITE_SEEDS
