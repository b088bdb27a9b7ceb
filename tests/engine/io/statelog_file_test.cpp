// Tests of engine/io/statelog_file.cpp: .sklog.npz round trips, numpy interoperability, the
// reference implementation's files, byte determinism, atomic writing and malformed archives.

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "engine/io/meta_toml.hpp"
#include "engine/io/npy.hpp"
#include "engine/io/npz_writer.hpp"
#include "engine/io/statelog_file.hpp"
#include "engine/io/work_limits.hpp"
#include "support/skip.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::EndsWith;
using Catch::Matchers::Equals;
using Catch::Matchers::StartsWith;
using Catch::Matchers::WithinAbs;
using skelarm::ArmModel;
using skelarm::ChannelInfo;
using skelarm::Link;
using skelarm::MetaValue;
using skelarm::StateLog;
using skelarm::io::LogFormatError;
using skelarm::io::NpzMember;
using Table = MetaValue::Table;
using Array = MetaValue::Array;
using Bytes = std::vector<std::uint8_t>;

/// Time accumulated by repeated t += dt drifts from k·dt by a few ulps over 1000 steps.
constexpr double kTimeAccumulationTol = 1e-12;
constexpr char kCreatedAt[] = "2026-12-13T15:06:33.252407+00:00";

/// A fresh, empty folder under the system's temporary folder, removed at scope exit.
struct TempDir {
  fs::path path;
  TempDir() {
    static std::atomic<int> counter{0};
    path = fs::temp_directory_path() / ("skelarm-statelog-test-" + std::to_string(::getpid()) +
                                        "-" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(path))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
};

Bytes read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& p, const Bytes& b) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

/// A log exercising every feature: scalar, (N, 1) and vector channels, an undescribed channel,
/// non-ASCII text, awkward doubles, extra tables and unknown metadata in its canonical order.
StateLog sample_log(std::size_t frames = 5) {
  std::mt19937_64 rng(42);
  const ArmModel arm = skelarm::test::random_arm(3, rng, true).with_gravity({0.0, -9.81});
  StateLog log;
  log.arm = arm;
  log.producer = "ComputedTorque";
  log.created_at = kCreatedAt;
  const int q = log.add_channel({"q", 3, "rad", "joint angle", skelarm::joint_columns(3)});
  const int tip = log.add_channel(
      {"tip", 2, "m", "Spitze \xe2\x80\x93 Position (\xc2\xb5m) \xf0\x9f\xa6\xbe", {"x", "y"}});
  const int s = log.add_channel({"solve_time", 0, "s", "MPC solve time", {}});
  const int one = log.add_channel({"single", 1, "", "one column", {"only"}});
  const int raw = log.add_channel({"raw", 2, "", "", {}});
  const double awkward[] = {-0.0, std::numeric_limits<double>::denorm_min(), 1e308, 0.1 + 0.2,
                            -std::numeric_limits<double>::infinity()};
  double t = 0.0;
  for (std::size_t k = 0; k < frames; ++k, t += 0.002) {
    log.begin_frame(t);
    log.set(q, skelarm::test::random_vector(3, rng, -3.0, 3.0));
    log.set(tip, skelarm::test::random_vector(2, rng, -1.0, 1.0));
    log.set(s, awkward[k % 5]);
    log.set(one, static_cast<double>(k));
    log.set(raw, Eigen::Vector2d(awkward[(k + 1) % 5], 1.0 / 3.0));
  }
  log.extra["source_config"]["skeleton"]["base_length"] = arm.base_length();
  log.extra["source_config"]["task"] = Table{{"type", "reaching"}, {"duration", 2.0}};
  log.extra["source_config"]["task"]["target"] =
      Table{{"pos", Array{0.55, 1.21}}, {"tolerance", 0.02}};
  log.extra["run"] = Table{
      {"duration", 2.0}, {"dt", 0.002}, {"grav_vec", Array{0.0, -9.81}}, {"enforce_limits", true}};
  log.extra["provenance"] = Table{{"skelarm", "0.1.0"}, {"steps", 1000}};
  // Unknown metadata in the order a read gives it: plain keys, [skeleton], [channels], tables.
  log.unknown["future_flag"] = true;
  log.unknown["skeleton"]["colour"] = "grey";
  log.unknown["channels"]["q"]["scale"] = 2.0;
  log.unknown["future"] = Table{{"a", 1}, {"list", Array{Table{{"k", "v"}}}}};
  return log;
}

/// True for "YYYY-MM-DDTHH:MM:SS.ffffff+00:00" (digits where the pattern has letters).
bool is_utc_timestamp(const std::string& s) {
  const std::string pattern = "dddd-dd-ddTdd:dd:dd.dddddd+00:00";
  if (s.size() != pattern.size()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool ok = pattern[i] == 'd' ? (s[i] >= '0' && s[i] <= '9') : s[i] == pattern[i];
    if (!ok) return false;
  }
  return true;
}

/// The message of the LogFormatError that reading `bytes` throws ("" when it reads fine).
std::string read_error(const Bytes& bytes, const std::string& name = "bad.sklog.npz") {
  try {
    (void)skelarm::io::read_state_log_bytes(bytes, name);
  } catch (const LogFormatError& e) {
    return e.what();
  }
  return "";
}

/// The members of a small valid log, for building malformed archives from.
std::vector<NpzMember> small_members() {
  StateLog log;
  log.created_at = kCreatedAt;
  const int q = log.add_channel({"q", 2, "rad", "joint angle", {"j1", "j2"}});
  for (int k = 0; k < 3; ++k) {
    log.begin_frame(0.1 * k);
    log.set(q, Eigen::Vector2d(k, -k));
  }
  return skelarm::io::read_npz(skelarm::io::write_state_log_bytes(log), "small");
}

Bytes without(std::vector<NpzMember> members, const std::string& name) {
  std::erase_if(members, [&](const NpzMember& m) { return m.name == name; });
  return skelarm::io::write_npz(members);
}

Bytes replaced(std::vector<NpzMember> members, const std::string& name, Bytes bytes) {
  for (NpzMember& m : members)
    if (m.name == name) m.bytes = std::move(bytes);
  return skelarm::io::write_npz(members);
}

Bytes patch(Bytes b, const std::string& from, std::string to) {
  const std::string s(b.begin(), b.end());
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  to.resize(from.size(), ' ');
  std::copy(to.begin(), to.end(), b.begin() + static_cast<std::ptrdiff_t>(at));
  return b;
}

Bytes member_bytes(const std::vector<NpzMember>& members, const std::string& name) {
  for (const NpzMember& m : members)
    if (m.name == name) return m.bytes;
  FAIL("no member " << name);
  return {};
}

/// `zip` (as write_npz writes it: no zip64, no data descriptors) with the uncompressed size its
/// local and central headers declare for member `name` set to `size`.
Bytes with_declared_size(Bytes zip, const std::string& name, std::uint32_t size) {
  const auto u16 = [&](std::size_t at) {
    return std::size_t{zip[at]} | std::size_t{zip[at + 1]} << 8;
  };
  const auto put32 = [&](std::size_t at) {
    for (int b = 0; b < 4; ++b)
      zip[at + static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(size >> (8 * b));
  };
  int patched = 0;
  for (std::size_t at = 0; at + 46 < zip.size(); ++at) {
    if (zip[at] != 'P' || zip[at + 1] != 'K') continue;
    const bool local = zip[at + 2] == 3 && zip[at + 3] == 4;
    const bool central = zip[at + 2] == 1 && zip[at + 3] == 2;
    if (!local && !central) continue;
    const std::size_t name_at = at + (local ? 30 : 46);
    const std::size_t name_len = u16(at + (local ? 26 : 28));
    if (name_len != name.size() ||
        !std::equal(name.begin(), name.end(), zip.begin() + static_cast<std::ptrdiff_t>(name_at)))
      continue;
    put32(at + (local ? 22 : 24));
    ++patched;
  }
  REQUIRE(patched == 2);
  return zip;
}

Bytes meta_member(const std::string& toml) {
  return skelarm::io::encode_npy_string(toml);
}

/// A Python interpreter with numpy: $SKELARM_PYTHON, python3 or /usr/bin/python3.
std::optional<std::string> python_with_numpy() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("SKELARM_PYTHON")) candidates.emplace_back(env);
  candidates.emplace_back("python3");
  candidates.emplace_back("/usr/bin/python3");
  for (const std::string& py : candidates) {
    const std::string probe = py + " -c \"import numpy\" >/dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) return py;
  }
  return std::nullopt;
}

/// python_with_numpy(), or nullopt after skipping the test (the caller then returns).
std::optional<std::string> python_with_numpy_or_skip() {
  auto python = python_with_numpy();
  if (!python)
    SKELARM_SKIP(
        "python3 with numpy not found (set SKELARM_PYTHON): numpy interoperability skipped");
  return python;
}

/// Run `script` with the interpreter; returns its standard output (stderr passes through).
std::string run_python(const std::string& python, const fs::path& script) {
  const std::string cmd = python + " " + script.string();
  FILE* pipe = ::popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0)
    out.append(buf, n);
  const int status = ::pclose(pipe);
  INFO("python output: " << out);
  REQUIRE(status == 0);
  return out;
}

}  // namespace

TEST_CASE("statelog_file: write then read gives the same log", "[io][npz][statelog]") {
  TempDir dir;
  const fs::path file = dir.path / "run.sklog.npz";
  const StateLog log = sample_log();
  skelarm::io::write_state_log(log, file);
  const StateLog back = skelarm::io::read_state_log(file);
  CHECK(back.frames() == log.frames());
  CHECK(back.channels() == log.channels());
  REQUIRE(back.arm.has_value());
  INFO("arm read: " << skelarm::to_string(*back.arm)
                    << "\nwritten: " << skelarm::to_string(*log.arm));
  CHECK(*back.arm == *log.arm);  // gravity comes back from [extra.run] grav_vec
  CHECK(back.extra == log.extra);
  CHECK(back.unknown == log.unknown);
  CHECK(back == log);
  CHECK(dir.entries() == std::vector<std::string>{"run.sklog.npz"});  // no temporary left

  SECTION("and again: the second file is byte-identical") {
    const fs::path again = dir.path / "again.sklog.npz";
    skelarm::io::write_state_log(back, again);
    CHECK(read_bytes(again) == read_bytes(file));
  }
  SECTION("logs without frames, arm or metadata") {
    StateLog empty;
    empty.created_at = kCreatedAt;
    empty.add_channel({"q", 2, "rad", "", {}});
    skelarm::io::write_state_log(empty, file);  // replaces the existing file
    CHECK(skelarm::io::read_state_log(file) == empty);
    StateLog bare;
    bare.created_at = kCreatedAt;
    bare.begin_frame(0.0);
    CHECK(skelarm::io::read_state_log_bytes(skelarm::io::write_state_log_bytes(bare), "b") == bare);
  }
}

TEST_CASE("statelog_file: archive members and metadata layout", "[io][npz][statelog]") {
  const StateLog log = sample_log();
  const auto members = skelarm::io::read_npz(skelarm::io::write_state_log_bytes(log), "run");
  std::vector<std::string> names;
  for (const auto& m : members)
    names.push_back(m.name);
  CHECK(names == std::vector<std::string>{"time.npy", "q.npy", "tip.npy", "solve_time.npy",
                                          "single.npy", "raw.npy", "__meta__.npy"});
  CHECK(skelarm::io::decode_npy(member_bytes(members, "solve_time.npy"), "f", "m").shape ==
        std::vector<std::size_t>{5});
  CHECK(skelarm::io::decode_npy(member_bytes(members, "single.npy"), "f", "m").shape ==
        std::vector<std::size_t>{5, 1});
  const std::string meta =
      skelarm::io::decode_npy_string(member_bytes(members, "__meta__.npy"), "f", "m");
  CHECK_THAT(meta, StartsWith("schema_version = 1\ncreated_at = \"" + std::string(kCreatedAt) +
                              "\"\nproducer = \"ComputedTorque\"\nfuture_flag = true\n\n"
                              "[skeleton]\nbase_length = "));
  CHECK_THAT(meta, Contains("\ncolour = \"grey\"\n\n[[skeleton.links]]\nlength = "));
  CHECK_THAT(meta, Contains("\n[channels.q]\nunit = \"rad\"\nlabel = \"joint angle\"\n"
                            "columns = [\"j1\", \"j2\", \"j3\"]\nscale = 2.0\n"));
  CHECK_THAT(meta, !Contains("[channels.raw]"));  // nothing to describe
  CHECK_THAT(meta, Contains("\n[extra.run]\nduration = 2.0\ndt = 0.002\n"
                            "grav_vec = [0.0, -9.81]\nenforce_limits = true\n"));
  CHECK_THAT(meta, Contains("\n[future]\na = 1\n\n[[future.list]]\nk = \"v\"\n"));
  CHECK(meta == skelarm::io::meta_to_toml(skelarm::io::state_log_meta(log, kCreatedAt)));
}

TEST_CASE("statelog_file: identical logs give identical bytes", "[io][npz][statelog]") {
  const Bytes a = skelarm::io::write_state_log_bytes(sample_log(50));
  const Bytes b = skelarm::io::write_state_log_bytes(sample_log(50));
  CHECK(a == b);
  // Zip local headers carry the fixed 1980-01-01 00:00 stamp; a log under 256 KiB is stored
  // (method 0), a larger one deflated (method 8).
  REQUIRE(a.size() > 30);
  CHECK(a[0] == 'P');
  CHECK(a[1] == 'K');
  CHECK((a[8] | (a[9] << 8)) == 0);       // compression method
  CHECK((a[10] | (a[11] << 8)) == 0);     // DOS time 00:00:00
  CHECK((a[12] | (a[13] << 8)) == 0x21);  // DOS date 1980-01-01
  const Bytes large = skelarm::io::write_state_log_bytes(sample_log(10000));
  REQUIRE(large.size() > 30);
  CHECK((large[8] | (large[9] << 8)) == 8);
  CHECK(skelarm::io::read_state_log_bytes(large, "large") == sample_log(10000));

  SECTION("an unstamped log is stamped at write time; only the stamp differs") {
    StateLog log = sample_log(50);
    log.created_at.clear();
    const StateLog back =
        skelarm::io::read_state_log_bytes(skelarm::io::write_state_log_bytes(log), "stamped");
    INFO("created_at = " << back.created_at);
    CHECK(is_utc_timestamp(back.created_at));
    StateLog restamped = back;
    restamped.created_at = kCreatedAt;
    CHECK(skelarm::io::write_state_log_bytes(restamped) == a);
  }
}

TEST_CASE("statelog_file: utc_timestamp_now is ISO 8601 UTC with microseconds",
          "[io][npz][statelog]") {
  const std::string now = skelarm::io::utc_timestamp_now();
  INFO("now = " << now);
  CHECK(is_utc_timestamp(now));
  CHECK(now.substr(0, 2) == "20");
  CHECK_FALSE(is_utc_timestamp("2026-12-13T15:06:33+00:00"));
}

TEST_CASE("statelog_file: writing is atomic and names the path on failure", "[io][npz][statelog]") {
  TempDir dir;
  const StateLog log = sample_log();

  SECTION("a folder that does not exist") {
    const fs::path file = dir.path / "missing" / "run.sklog.npz";
    try {
      skelarm::io::write_state_log(log, file);
      FAIL("wrote into a missing folder");
    } catch (const fs::filesystem_error& e) {
      CHECK(e.path1() == file);
      CHECK_THAT(e.what(), Contains("cannot write state log"));
      CHECK_THAT(e.what(), Contains(file.string()));
      CHECK(e.code() == std::errc::no_such_file_or_directory);
    }
    CHECK(dir.entries().empty());
  }
  SECTION("a target that cannot be replaced leaves nothing behind") {
    const fs::path file = dir.path / "run.sklog.npz";
    fs::create_directories(file / "occupied");  // a non-empty folder where the file should go
    CHECK_THROWS_AS(skelarm::io::write_state_log(log, file), fs::filesystem_error);
    CHECK(dir.entries() == std::vector<std::string>{"run.sklog.npz"});
    CHECK(fs::is_directory(file));
  }
  SECTION("to a stream") {
    std::ostringstream out;
    skelarm::io::write_state_log(log, out);
    const std::string s = out.str();
    CHECK(Bytes(s.begin(), s.end()) == skelarm::io::write_state_log_bytes(log));
  }
  SECTION("an existing file is replaced whole") {
    const fs::path file = dir.path / "run.sklog.npz";
    write_bytes(file, Bytes(100000, 0xaa));
    skelarm::io::write_state_log(log, file);
    CHECK(read_bytes(file) == skelarm::io::write_state_log_bytes(log));
    CHECK(dir.entries() == std::vector<std::string>{"run.sklog.npz"});
  }
  SECTION("a log that cannot be represented is refused before touching the disk") {
    StateLog broken = log;
    broken.set_time({0.0, 1.0});  // channels now hold no data for those frames
    CHECK_THROWS_WITH(skelarm::io::write_state_log(broken, dir.path / "x.sklog.npz"),
                      Contains("write_state_log: channel 'q' has 0 values, expected 6"));
    StateLog clash = log;
    clash.unknown["producer"] = "me";
    CHECK_THROWS_WITH(skelarm::io::write_state_log(clash, dir.path / "x.sklog.npz"),
                      Contains("StateLog::unknown: 'producer' collides"));
    CHECK(dir.entries().empty());
  }
}

TEST_CASE("statelog_file: numpy reads what we write", "[io][npz][statelog][python]") {
  const auto python = python_with_numpy_or_skip();
  if (!python) return;
  TempDir dir;
  const fs::path file = dir.path / "run.sklog.npz";
  const StateLog log = sample_log();
  skelarm::io::write_state_log(log, file);
  const fs::path script = dir.path / "check.py";
  {
    std::ofstream py(script);
    py << R"(import io, json, sys, zipfile
import numpy as np
path = sys.argv[1] if len(sys.argv) > 1 else )"
       << nlohmann::json(file.string()).dump() << R"(
d = np.load(path)
out = {"files": d.files, "arrays": {}, "same_bytes": {}}
for k in d.files:
    a = d[k]
    out["arrays"][k] = {"dtype": a.dtype.str, "shape": list(a.shape)}
    if a.dtype.kind == "f":
        out["arrays"][k]["hex"] = [float(x).hex() for x in a.ravel()]
with zipfile.ZipFile(path) as z:
    out["methods"] = [i.compress_type for i in z.infolist()]
    out["dates"] = [list(i.date_time) for i in z.infolist()]
    for i in z.infolist():
        b = io.BytesIO()
        np.save(b, np.load(io.BytesIO(z.read(i.filename))))
        out["same_bytes"][i.filename] = b.getvalue() == z.read(i.filename)
meta = str(d["__meta__"])
out["meta"] = meta
try:
    import tomllib
    out["toml"] = tomllib.loads(meta)
except ImportError:
    pass
print(json.dumps(out))
)";
  }
  const nlohmann::json got = nlohmann::json::parse(run_python(*python, script));
  CHECK(got["files"] ==
        nlohmann::json::array({"time", "q", "tip", "solve_time", "single", "raw", "__meta__"}));
  CHECK(got["arrays"]["time"]["shape"] == nlohmann::json::array({5}));
  CHECK(got["arrays"]["q"]["shape"] == nlohmann::json::array({5, 3}));
  CHECK(got["arrays"]["solve_time"]["shape"] == nlohmann::json::array({5}));
  CHECK(got["arrays"]["single"]["shape"] == nlohmann::json::array({5, 1}));
  CHECK(got["arrays"]["q"]["dtype"] == "<f8");
  CHECK(got["arrays"]["__meta__"]["dtype"].get<std::string>().rfind("<U", 0) == 0);
  CHECK(got["arrays"]["__meta__"]["shape"] == nlohmann::json::array());
  // Every value bit for bit (float.hex is exact), including -0.0, subnormals and -inf.
  for (const ChannelInfo& c : log.channels()) {
    const auto& hex = got["arrays"][c.name]["hex"];
    const auto& raw = log.raw(log.index(c.name));
    REQUIRE(hex.size() == raw.size());
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const double v = std::strtod(hex[i].get<std::string>().c_str(), nullptr);
      INFO(c.name << "[" << i << "] = " << hex[i]);
      CHECK(std::bit_cast<std::uint64_t>(v) == std::bit_cast<std::uint64_t>(raw[i]));
    }
  }
  for (const auto& [member, same] : got["same_bytes"].items()) {
    INFO("member " << member << ": our NPY bytes equal numpy's np.save of the same array");
    CHECK(same.get<bool>());
  }
  // Deflated (8), or stored (0) where deflate saves less than 10 % (npz_writer_test).
  for (const auto& method : got["methods"])
    CHECK((method == 8 || method == 0));
  CHECK(got["dates"][0] == nlohmann::json::array({1980, 1, 1, 0, 0, 0}));
  CHECK(got["meta"] == skelarm::io::meta_to_toml(skelarm::io::state_log_meta(log, kCreatedAt)));
  if (got.contains("toml")) {
    const auto& t = got["toml"];
    CHECK(t["schema_version"] == 1);
    CHECK(t["channels"]["tip"]["label"] == log.info(log.index("tip")).label);
    CHECK(t["skeleton"]["links"].size() == 3);
    CHECK(t["skeleton"]["links"][1]["m"].get<double>() == log.arm->link(1).mass);
    CHECK(t["extra"]["run"]["grav_vec"] == nlohmann::json::array({0.0, -9.81}));
  } else {
    WARN("Python has no tomllib (3.11+): metadata not parsed by Python");
  }
}

TEST_CASE("statelog_file: numpy reads stored, deflated and zip64 members bit for bit",
          "[io][npz][statelog][python]") {
  const auto python = python_with_numpy_or_skip();
  if (!python) return;
  TempDir dir;
  // A channel deflate shrinks (a ramp), one it cannot (all bit patterns), small and large.
  std::mt19937_64 rng(5);
  std::vector<NpzMember> members;
  for (const std::size_t n : {300u, 40000u}) {
    std::vector<double> ramp(n), noise(n);
    for (std::size_t i = 0; i < n; ++i) {
      ramp[i] = 1e-3 * static_cast<double>(i / 16);
      noise[i] = std::bit_cast<double>(rng());
    }
    members.push_back({"ramp" + std::to_string(n) + ".npy",
                       skelarm::io::encode_npy(ramp, std::vector<std::size_t>{n})});
    members.push_back({"noise" + std::to_string(n) + ".npy",
                       skelarm::io::encode_npy(noise, std::vector<std::size_t>{n / 4, 4})});
  }
  std::vector<skelarm::io::ZipMemberInput> inputs;
  for (const NpzMember& m : members) {
    inputs.push_back({.name = m.name, .body = m.bytes});
    std::ofstream(dir.path / m.name, std::ios::binary)
        .write(reinterpret_cast<const char*>(m.bytes.data()),
               static_cast<std::streamsize>(m.bytes.size()));
  }
  for (const auto& [label, zip64_from] :
       {std::pair{"plain", std::uint64_t{0xFFFFFFFF}}, std::pair{"zip64", std::uint64_t{1}}}) {
    const fs::path file = dir.path / (std::string(label) + ".npz");
    const Bytes zip = skelarm::io::write_zip(inputs, {.zip64_from = zip64_from});
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(zip.data()), static_cast<std::streamsize>(zip.size()));
    const fs::path script = dir.path / "check_members.py";
    std::ofstream(script) << R"(import json, sys, zipfile
import numpy as np
path, folder = sys.argv[1], sys.argv[2]
with zipfile.ZipFile(path) as z:
    bad = z.testzip()
    methods = {i.filename: i.compress_type for i in z.infolist()}
d = np.load(path)
same = {}
for k in d.files:
    a, b = d[k], np.load(folder + "/" + k + ".npy")
    same[k] = a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
print(json.dumps({"bad": bad, "methods": methods, "same": same}))
)";
    INFO(label);
    const nlohmann::json got = nlohmann::json::parse(run_python(
        *python, fs::path(script.string() + " " + file.string() + " " + dir.path.string())));
    CHECK(got["bad"].is_null());  // every CRC checks
    CHECK(got["methods"] == nlohmann::json({{"ramp300.npy", 8},
                                            {"noise300.npy", 0},
                                            {"ramp40000.npy", 8},
                                            {"noise40000.npy", 0}}));
    CHECK(got["same"] ==
          nlohmann::json(
              {{"ramp300", true}, {"noise300", true}, {"ramp40000", true}, {"noise40000", true}}));
    CHECK(skelarm::io::read_npz(zip, label) == members);
  }
}

TEST_CASE("statelog_file: the reference implementation's computed-torque log",
          "[io][npz][statelog][reference]") {
  const fs::path file = skelarm::test::reference_path("reach_computed_torque.sklog.npz");
  if (!fs::exists(file)) {
    SKELARM_SKIP("reference fixture " << file.string() << " not found: conformance test skipped");
    return;
  }
  const StateLog log = skelarm::io::read_state_log(file);
  CHECK(log.frames() == 1001);
  CHECK(log.producer == "ComputedTorque");
  CHECK(log.created_at == "2026-12-13T15:10:41.684406+00:00");
  std::vector<std::string> names;
  for (const ChannelInfo& c : log.channels()) {
    names.push_back(c.name);
    CHECK(c.width == 2);
  }
  CHECK(names == std::vector<std::string>{"q", "dq", "tau", "q_ref", "error"});
  CHECK(log.info(log.index("q")) == ChannelInfo{"q", 2, "rad", "joint angle", {"j1", "j2"}});
  CHECK(log.info(log.index("tau")).label == "applied joint torque");
  CHECK(log.info(log.index("q_ref")).unit.empty());  // the reference leaves it undescribed
  REQUIRE(log.arm.has_value());
  CHECK(*log.arm == skelarm::default_two_link_arm());
  CHECK(log.time().front() == 0.0);
  CHECK_THAT(log.time().back(), WithinAbs(2.0, kTimeAccumulationTol));
  CHECK_THAT(log.time()[1], WithinAbs(0.002, kTimeAccumulationTol));
  const MetaValue* run = log.extra.find("run");
  REQUIRE(run != nullptr);
  CHECK(*run->find("dt") == MetaValue(0.002));
  CHECK(*run->find("enforce_limits") == MetaValue(true));
  const MetaValue* config = log.extra.find("source_config");
  REQUIRE(config != nullptr);
  CHECK(*config->find("controller")->find("type") == MetaValue("computed_torque"));
  CHECK(config->find("skeleton")->find("link")->array().size() == 2);
  CHECK(log.extra.find("provenance")->find("numpy") != nullptr);
  CHECK(log.unknown.table().empty());
  // error = q_ref − q, frame by frame.
  for (std::size_t k = 0; k < log.frames(); k += 100) {
    const Eigen::VectorXd e = log.at(log.index("q_ref"), k) - log.at(log.index("q"), k);
    SKELARM_REQUIRE_NEAR(e, log.at(log.index("error"), k), 0.0, 1e-15);
  }

  SECTION("its NPY members are re-encoded byte for byte") {
    const auto members = skelarm::io::read_npz(read_bytes(file), file.string());
    for (const NpzMember& m : members) {
      INFO("member " << m.name);
      if (m.name == "__meta__.npy") {
        const std::string text = skelarm::io::decode_npy_string(m.bytes, "ref", m.name);
        CHECK(skelarm::io::encode_npy_string(text) == m.bytes);
      } else {
        const auto a = skelarm::io::decode_npy(m.bytes, "ref", m.name);
        CHECK(skelarm::io::encode_npy(a.data, a.shape) == m.bytes);
      }
    }
  }
  SECTION("rewriting it reproduces every member byte for byte, metadata included") {
    const auto ours = skelarm::io::read_npz(skelarm::io::write_state_log_bytes(log), "ours");
    const auto theirs = skelarm::io::read_npz(read_bytes(file), file.string());
    CHECK(ours == theirs);
  }
  SECTION("and survive our round trip") {
    CHECK(skelarm::io::read_state_log_bytes(skelarm::io::write_state_log_bytes(log), "again") ==
          log);
  }
}

TEST_CASE("statelog_file: the reference implementation's demonstration recording",
          "[io][npz][statelog][reference]") {
  const fs::path file = skelarm::test::reference_path("demo_recording.sklog.npz");
  if (!fs::exists(file)) {
    SKELARM_SKIP("reference fixture " << file.string() << " not found: conformance test skipped");
    return;
  }
  const StateLog log = skelarm::io::read_state_log(file);
  CHECK(log.frames() == 101);
  CHECK(log.producer == "trajectory_recorder");
  REQUIRE(log.channels().size() == 2);
  CHECK(log.info(0) == ChannelInfo{"q", 2, "rad", "joint angle", {"j1", "j2"}});
  CHECK(log.info(1) == ChannelInfo{"tip", 2, "m", "tip position", {"x", "y"}});
  REQUIRE(log.arm.has_value());
  CHECK(*log.arm == skelarm::default_two_link_arm());
  CHECK_THAT(log.time()[1], WithinAbs(0.02, kTimeAccumulationTol));
  CHECK_THAT(log.time().back(), WithinAbs(2.0, kTimeAccumulationTol));
  CHECK(log.extra.table().empty());
  CHECK(log.unknown.table().empty());
  CHECK(skelarm::io::read_npz(skelarm::io::write_state_log_bytes(log), "ours") ==
        skelarm::io::read_npz(read_bytes(file), file.string()));
  // The recording is every 10th frame of the computed-torque run.
  const fs::path run_file = skelarm::test::reference_path("reach_computed_torque.sklog.npz");
  if (fs::exists(run_file)) {
    const StateLog run = skelarm::io::read_state_log(run_file);
    for (std::size_t k = 0; k < log.frames(); k += 10)
      SKELARM_REQUIRE_NEAR(log.at(0, k), run.at(run.index("q"), 10 * k), 0.0, 0.0);
  }
}

TEST_CASE("statelog_file: malformed archives are rejected with a message", "[io][npz][statelog]") {
  const auto members = small_members();
  REQUIRE(read_error(skelarm::io::write_npz(members)).empty());
  const std::string p = "bad.sklog.npz: ";

  SECTION("not a zip archive") {
    const std::string text = "hello, this is not a zip archive at all";
    CHECK_THAT(read_error(Bytes(text.begin(), text.end())),
               Equals(p + "not a zip archive (libzip: Not a zip archive)"));
    CHECK_THAT(read_error({}), Equals(p + "empty file, not a zip archive"));
  }
  SECTION("a truncated archive") {
    Bytes b = skelarm::io::write_npz(members);
    b.resize(b.size() / 2);
    CHECK_THAT(read_error(b), StartsWith(p + "not a zip archive (libzip: "));
  }
  SECTION("a corrupt member") {
    Bytes b = skelarm::io::write_npz(members);
    // Damage the last 10 bytes of q.npy's data (the second member; stored, as the log is
    // small): past the NPY header, so only the CRC check can tell.
    const std::string s(b.begin(), b.end());
    const auto name_at = s.find("q.npy");
    REQUIRE(name_at != std::string::npos);
    const std::size_t header = name_at - 30;
    const std::size_t data = name_at + 5 + (b[header + 28] | (b[header + 29] << 8));
    const std::size_t packed = b[header + 18] | (b[header + 19] << 8) | (b[header + 20] << 16);
    REQUIRE(packed > 12);
    for (std::size_t i = data + packed - 10; i < data + packed; ++i)
      b[i] ^= 0x5a;
    CHECK_THAT(read_error(b), StartsWith(p + "q.npy: corrupt member (libzip: "));
  }
  SECTION("missing time.npy") {
    CHECK_THAT(read_error(without(members, "time.npy")),
               Equals(p + "missing member time.npy (members: q.npy, __meta__.npy)"));
  }
  SECTION("missing __meta__.npy") {
    CHECK_THAT(read_error(without(members, "__meta__.npy")),
               Equals(p + "missing member __meta__.npy (members: time.npy, q.npy)"));
  }
  SECTION("'<i4' data") {
    CHECK_THAT(read_error(replaced(members, "q.npy",
                                   patch(member_bytes(members, "q.npy"), "'<f8'", "'<i4'"))),
               Equals(p + "q.npy: dtype '<i4' is not float64 ('<f8')"));
  }
  SECTION("'>f8' data") {
    CHECK_THAT(read_error(replaced(members, "time.npy",
                                   patch(member_bytes(members, "time.npy"), "'<f8'", "'>f8'"))),
               Equals(p + "time.npy: big-endian data ('>f8') is not supported; expected "
                          "little-endian float64 ('<f8')"));
  }
  SECTION("Fortran order") {
    CHECK_THAT(read_error(replaced(members, "q.npy",
                                   patch(member_bytes(members, "q.npy"), "False", "True"))),
               Equals(p + "q.npy: Fortran-order data is not supported (fortran_order must be "
                          "False)"));
  }
  SECTION("a truncated member") {
    Bytes q = member_bytes(members, "q.npy");
    q.resize(q.size() - 8);
    CHECK_THAT(read_error(replaced(members, "q.npy", q)),
               Equals(p + "q.npy: truncated data: shape (3, 2) needs 48 bytes, the member has 40"));
  }
  SECTION("time and channel lengths differ") {
    const Bytes q = skelarm::io::encode_npy(std::vector<double>(4), std::vector<std::size_t>{2, 2});
    CHECK_THAT(read_error(replaced(members, "q.npy", q)),
               Equals(p + "q.npy: 2 rows but time.npy has 3 samples"));
    const Bytes time2d =
        skelarm::io::encode_npy(std::vector<double>(3), std::vector<std::size_t>{3, 1});
    CHECK_THAT(read_error(replaced(members, "time.npy", time2d)),
               Equals(p + "time.npy: expected shape (N,), got (3, 1)"));
    const Bytes cube =
        skelarm::io::encode_npy(std::vector<double>(6), std::vector<std::size_t>{3, 2, 1});
    CHECK_THAT(read_error(replaced(members, "q.npy", cube)),
               Equals(p + "q.npy: expected shape (N,) or (N, k), got (3, 2, 1)"));
    const Bytes no_columns = skelarm::io::encode_npy({}, std::vector<std::size_t>{3, 0});
    CHECK_THAT(read_error(replaced(members, "q.npy", no_columns)),
               Equals(p + "q.npy: shape (3, 0) has an unusable number of columns"));
  }
  SECTION("members that are not NAME.npy, or twice") {
    auto extra = members;
    extra.push_back({"notes.txt", {'h', 'i'}});
    CHECK_THAT(read_error(skelarm::io::write_npz(extra)),
               Equals(p + "notes.txt: unexpected member (a StateLog holds only NAME.npy arrays)"));
    // libzip refuses to add a name twice, so rename a copy in the finished archive.
    auto twice = members;
    twice.push_back({"x.npy", member_bytes(members, "q.npy")});
    Bytes b = skelarm::io::write_npz(twice);
    std::string s(b.begin(), b.end());
    for (auto at = s.find("x.npy"); at != std::string::npos; at = s.find("x.npy", at))
      s[at] = 'q';
    CHECK_THAT(read_error(Bytes(s.begin(), s.end())), Equals(p + "two members have the same name "
                                                                 "(libzip: File already exists)"));
  }
  SECTION("a description of time is not a channel's: kept as unknown metadata") {
    const StateLog log = skelarm::io::read_state_log_bytes(
        replaced(members, "__meta__.npy",
                 meta_member("schema_version = 1\ncreated_at = \"" + std::string(kCreatedAt) +
                             "\"\n[channels.time]\nunit = \"s\"\n")),
        "t");
    CHECK(log.unknown == MetaValue(Table{{"channels", Table{{"time", Table{{"unit", "s"}}}}}}));
    CHECK(skelarm::io::read_state_log_bytes(skelarm::io::write_state_log_bytes(log), "t") == log);
  }
  SECTION("a metadata member that is not a string") {
    CHECK_THAT(read_error(replaced(
                   members, "__meta__.npy",
                   skelarm::io::encode_npy(std::vector<double>(1), std::vector<std::size_t>{1}))),
               Equals(p + "__meta__.npy: dtype '<f8' is not a unicode string ('<U…')"));
  }
  SECTION("bad metadata") {
    const auto meta_error = [&](const std::string& toml) {
      return read_error(replaced(members, "__meta__.npy", meta_member(toml)));
    };
    CHECK_THAT(meta_error("schema_version = 1\nproducer = \"x\n"),
               StartsWith(p + "__meta__.npy: TOML syntax error at line 2, column "));
    CHECK_THAT(meta_error("producer = \"x\"\n"),
               Equals(p + "__meta__.npy: schema_version: missing required key (expected 1)"));
    CHECK_THAT(meta_error("schema_version = 2\n"),
               Equals(p + "__meta__.npy: schema_version: unsupported version 2 (this program "
                          "reads 1)"));
    CHECK_THAT(meta_error("schema_version = \"1\"\n"),
               Equals(p + "__meta__.npy: schema_version: expected the integer 1, got a string"));
    CHECK_THAT(meta_error("schema_version = 1\nproducer = 3\n"),
               Equals(p + "__meta__.npy: producer: expected a string, got an integer"));
    CHECK_THAT(meta_error("schema_version = 1\n[channels.q]\nunit = 1\n"),
               Equals(p + "__meta__.npy: channels.q.unit: expected a string, got an integer"));
    CHECK_THAT(meta_error("schema_version = 1\n[channels.q]\ncolumns = [\"a\", 2]\n"),
               Equals(p + "__meta__.npy: channels.q.columns[1]: expected a string, got an "
                          "integer"));
    CHECK_THAT(meta_error("schema_version = 1\n[channels.q]\ncolumns = [\"a\", \"b\", \"c\"]\n"),
               Equals(p + "q.npy: StateLog: channel 'q' has 3 column names for width 2"));
    CHECK_THAT(meta_error("schema_version = 1\n[channels.dq]\nunit = \"rad/s\"\n"),
               Equals(p + "__meta__.npy: channels.dq: describes a channel the archive does not "
                          "have (no member dq.npy)"));
    CHECK_THAT(meta_error("schema_version = 1\nextra = 5\n"),
               Equals(p + "__meta__.npy: extra: expected a table, got an integer"));
    const std::string link = "length = 1.0\nm = 1.0\ni = 0.1\nrgx = 0.5\nrgy = 0.0\n";
    CHECK_THAT(meta_error("schema_version = 1\n[[skeleton.links]]\n" + link + "qmin = -1.0\n"),
               Equals(p + "__meta__.npy: skeleton.links[0].qmax: missing required key"));
    CHECK_THAT(meta_error("schema_version = 1\n[[skeleton.links]]\n" + link +
                          "qmin = -1.0\nqmax = 1.0\ncolour = \"red\"\n"),
               Equals(p + "__meta__.npy: skeleton.links[0].colour: unknown key; expected one of "
                          "length, m, i, rgx, rgy, qmin, qmax"));
    CHECK_THAT(meta_error("schema_version = 1\n[[skeleton.links]]\n" +
                          std::string("length = 1.0\nm = -1\ni = 0.1\nrgx = 0.5\nrgy = 0.0\n") +
                          "qmin = -1.0\nqmax = 1.0\n"),
               Equals(p + "__meta__.npy: skeleton: link 1: mass must be >= 0, got -1"));
    CHECK_THAT(meta_error("schema_version = 1\n[skeleton]\nbase_length = 0.0\n"),
               Equals(p + "__meta__.npy: skeleton: missing required key 'links'"));
    CHECK_THAT(meta_error("schema_version = 1\n[[skeleton.links]]\n" + link +
                          "qmin = \"low\"\nqmax = 1.0\n"),
               Equals(p + "__meta__.npy: skeleton.links[0].qmin: expected a number, got a "
                          "string"));
  }
  SECTION("an unreadable file") {
    try {
      (void)skelarm::io::read_state_log("/nonexistent/run.sklog.npz");
      FAIL("read a missing file");
    } catch (const LogFormatError& e) {
      CHECK_THAT(e.what(), Equals("/nonexistent/run.sklog.npz: cannot open the log: No such file "
                                  "or directory"));
    }
  }
}

TEST_CASE("statelog_file: mutated archives never crash the reader", "[io][npz][statelog]") {
  // Flipped and truncated bytes anywhere must give a log or a LogFormatError, nothing else.
  constexpr int kMutants = 1500;
  std::mt19937_64 rng(1213);
  const Bytes seed = skelarm::io::write_npz(small_members());
  int rejected = 0;
  for (int i = 0; i < kMutants; ++i) {
    Bytes b = seed;
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < edits && !b.empty(); ++k) {
      const std::size_t at = rng() % b.size();
      if (rng() % 4 == 0)
        b.resize(at);
      else
        b[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    }
    try {
      (void)skelarm::io::read_state_log_bytes(b, "fuzz");
    } catch (const LogFormatError&) {
      ++rejected;
    }
  }
  CHECK(rejected > kMutants / 2);
}

TEST_CASE("statelog_file: a zip bomb is refused before it inflates",
          "[io][npz][statelog][hostile]") {
  const auto members = small_members();
  const std::string p = "bad.sklog.npz: ";
  const Bytes good = skelarm::io::write_npz(members);
  const std::size_t q_size = member_bytes(members, "q.npy").size();

  SECTION("a header claiming a 2 GB array") {
    const Bytes empty = skelarm::io::encode_npy({}, std::vector<std::size_t>{0});
    std::string text(empty.begin(), empty.end());
    const std::size_t at = text.find("(0,), }        ");
    REQUIRE(at != std::string::npos);
    text.replace(at, 15, "(250000000,), }");
    CHECK_THAT(read_error(replaced(members, "q.npy", Bytes(text.begin(), text.end()))),
               Equals(p + "q.npy: its header describes 2000000000 bytes of data (dtype '<f8', "
                          "shape (250000000,)), more than the 1073741824 bytes a log may hold; "
                          "raise the limit with --max-log-gib N"));
  }
  SECTION("declared sizes above the limit, alone or in total") {
    CHECK_THAT(read_error(with_declared_size(good, "q.npy", 0xF0000000u)),
               StartsWith(p + "q.npy: the zip entry declares 4026531840 bytes uncompressed, "
                              "which makes "));
    std::vector<NpzMember> two = members;
    two.push_back({"r.npy", member_bytes(members, "q.npy")});
    Bytes b = with_declared_size(skelarm::io::write_npz(two), "q.npy", 600u << 20);
    b = with_declared_size(b, "r.npy", 600u << 20);
    CHECK_THAT(read_error(b), Contains(p + "r.npy: the zip entry declares 629145600 bytes"));
    CHECK_THAT(read_error(b), EndsWith("more than the 1073741824 bytes a log may hold; raise the "
                                       "limit with --max-log-gib N"));
    // --max-log-gib 2 admits the declared total (the members then fail as truncated data).
    const skelarm::io::WorkLimits saved = skelarm::io::work_limits();
    skelarm::io::set_work_limits({.max_log_gib = 2});
    const std::string raised = read_error(b);
    skelarm::io::set_work_limits(saved);
    CHECK_THAT(raised, !Contains("a log may hold"));
  }
  SECTION("a declared size that differs from the header's, before inflating") {
    CHECK_THAT(
        read_error(with_declared_size(good, "q.npy", static_cast<std::uint32_t>(q_size - 8))),
        Equals(p + "q.npy: truncated data: shape (3, 2) needs 48 bytes, the member has 40"));
    CHECK_THAT(
        read_error(with_declared_size(good, "q.npy", static_cast<std::uint32_t>(q_size + 500000))),
        Equals(p + "q.npy: 500000 unexpected bytes after the data (shape (3, 2) needs 48)"));
  }
  SECTION("a member inflating past its declared size") {
    Bytes padded = member_bytes(members, "q.npy");
    padded.resize(padded.size() + 100000, 0);
    const Bytes b = with_declared_size(replaced(members, "q.npy", padded), "q.npy",
                                       static_cast<std::uint32_t>(q_size));
    const std::string err = read_error(b);
    CHECK_THAT(err, StartsWith(p + "q.npy: corrupt member"));
  }
  SECTION("a member that is not an array of doubles or a string keeps only its first bytes") {
    const std::vector<NpzMember> notes{{"notes.txt", Bytes(200000, 'a')}};
    const auto read = skelarm::io::read_npz(skelarm::io::write_npz(notes), "n");
    REQUIRE(read.size() == 1);
    CHECK(read[0].bytes == Bytes(10, 'a'));  // a wrong magic: the header is not read
    // A header that is not float64 or a string: the data is not inflated either.
    Bytes ints =
        skelarm::io::encode_npy(std::vector<double>(20000), std::vector<std::size_t>{20000});
    const std::size_t header_end = ints.size() - 20000 * 8;
    ints[std::string(ints.begin(), ints.end()).find("<f8") + 1] = 'i';
    const auto int_read = skelarm::io::read_npz(skelarm::io::write_npz({{{"i.npy", ints}}}), "n");
    CHECK(int_read[0].bytes ==
          Bytes(ints.begin(), ints.begin() + static_cast<std::ptrdiff_t>(header_end)));
  }
}

TEST_CASE("statelog_file: logs are read only from regular files", "[io][npz][statelog][hostile]") {
  const TempDir dir;
  const fs::path fifo = dir.path / "fifo.sklog.npz";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const auto error_of = [](const fs::path& path) {
    try {
      (void)skelarm::io::read_state_log(path);
    } catch (const LogFormatError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(error_of("/dev/zero"),
             Equals("/dev/zero: the log is a character device; skelarm reads regular files only"));
  CHECK_THAT(error_of(fifo),
             Equals(fifo.string() + ": the log is a FIFO; skelarm reads regular files only"));
  CHECK_THAT(error_of(dir.path),
             Equals(dir.path.string() + ": the log is a folder; skelarm reads regular files only"));
}

TEST_CASE("statelog_file: a name libzip cannot store is refused before the archive is built",
          "[io][npz][statelog]") {
  // libzip keeps UTF-8 member names without C0 controls or DEL (a fuzzer found "\f" in a
  // channel name failing inside zip_file_add): both writers say so as a bad argument, and the
  // reader refuses such a name too, so whatever it reads can be written again.
  StateLog log;
  const int c = log.add_channel({"odd\fname", 0, "", "", {}});
  log.begin_frame(0.0);
  log.set(c, 1.0);
  CHECK_THROWS_AS(skelarm::io::write_state_log_bytes(log), std::invalid_argument);
  CHECK_THROWS_WITH(skelarm::io::write_state_log_bytes(log),
                    Contains("odd\\x0cname") && Contains("control character (U+000C)"));
  const std::vector<skelarm::io::NpzMember> members{{"tab\there.npy", {1, 2, 3}}};
  CHECK_THROWS_AS(skelarm::io::write_npz(members), std::invalid_argument);
  const std::vector<skelarm::io::NpzMember> del{{"del\x7f.npy", {1}}};
  CHECK_THROWS_WITH(skelarm::io::write_npz(del), Contains("control character (U+007F)"));
  const std::vector<skelarm::io::NpzMember> fine{{"ok \xc2\xb5 name.npy", {1}}};
  CHECK_NOTHROW(skelarm::io::write_npz(fine));
}
