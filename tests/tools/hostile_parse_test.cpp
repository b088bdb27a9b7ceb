// Hostile input to the parsers, through the real binary under a 512 MB address space and a 5 s
// deadline: logs that are devices or FIFOs, a zip bomb, and scenario, override and metadata TOML
// nested 10 000 levels deep. Each is refused with exit 2 and a message naming the file (and the
// line and column where it has them), and nothing in the sandbox changes.

#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bounded_run.hpp"
#include "cli_run.hpp"
#include "support/skip.hpp"

namespace fs = std::filesystem;
using Catch::Contains;
using skelarm::test::BoundedResult;
using skelarm::test::run_bounded;

namespace {

constexpr char kPython[] = "/usr/bin/python3";

/// A folder holding the built-in reach scenario; `write` adds files.
struct ParseSandbox {
  fs::path root;
  explicit ParseSandbox(const std::string& name)
      : root(skelarm::test::fresh_dir("hostile_parse_" + name)) {
    write("reach.toml", skelarm::test::read_text(skelarm::test::scenario_path("reach.toml")));
  }
  void write(const std::string& rel, const std::string& text) const {
    std::ofstream(root / rel, std::ios::binary) << text;
  }
  /// Runs `script` with /usr/bin/python3 (numpy) in the sandbox; false when that fails.
  bool python(const std::string& script) const {
    write("make.py", script);
    const std::string cmd = "cd " + skelarm::test::shell_quote(root.string()) + " && " + kPython +
                            " make.py >/dev/null 2>&1";
    const bool ok = std::system(cmd.c_str()) == 0;
    fs::remove(root / "make.py");
    return ok;
  }
};

/// Whether /usr/bin/python3 can import numpy.
bool have_numpy() {
  return fs::exists(kPython) &&
         std::system((std::string(kPython) + " -c 'import numpy' >/dev/null 2>&1").c_str()) == 0;
}

/// Runs `args` in `box` and checks a bounded refusal: exit 2 within 5 s and 512 MB, stderr
/// holding `message`, no internal-error text, and the sandbox as it was.
BoundedResult check_refused(const ParseSandbox& box, const std::vector<std::string>& args,
                            const std::string& message) {
  const auto before = skelarm::test::snapshot(box.root);
  const BoundedResult r = run_bounded(args, box.root);
  INFO("skelarm " << args.front() << " ... stderr: " << r.err);
  CHECK_FALSE(r.timed_out);
  CHECK(r.exit_code == 2);
  CHECK(r.seconds < 5.0);
  CHECK(r.peak_rss_kib < 512 * 1024);
  CHECK_THAT(r.err, Contains(message));
  CHECK_THAT(r.err,
             !Contains("internal error") && !Contains("bad_alloc") && !Contains("vector::reserve"));
  CHECK(skelarm::test::changed_entries(before, skelarm::test::snapshot(box.root)).empty());
  return r;
}

}  // namespace

TEST_CASE("hostile: a log that is a device or a FIFO is refused unread", "[cli][hostile]") {
  const ParseSandbox box("device");
  REQUIRE(::mkfifo((box.root / "fifo.sklog.npz").c_str(), 0600) == 0);
  const std::string device = "the log is a character device; skelarm reads regular files only";
  check_refused(box, {"export", "/dev/zero", "--format", "csv", "-o", "z.csv"},
                "/dev/zero: " + device);
  check_refused(box, {"report", "/dev/zero", "--out", "z"}, "/dev/zero: " + device);
  check_refused(box, {"export", "fifo.sklog.npz", "--format", "json", "-o", "f.json"},
                "fifo.sklog.npz: the log is a FIFO; skelarm reads regular files only");
  check_refused(box, {"rerun", "fifo.sklog.npz", "--out", "f"},
                "fifo.sklog.npz: the log is a FIFO");
}

TEST_CASE("hostile: a zip bomb log is refused from its headers", "[cli][hostile]") {
  if (!have_numpy()) {
    SKELARM_SKIP(kPython << " with numpy is needed to write the zip bomb");
    return;
  }
  const ParseSandbox box("bomb");
  // 1.1 MB on disk: a zip64 'q.npy' member whose header claims 250 000 000 doubles (2 GB),
  // followed by 2 000 MiB of zeros that deflate to almost nothing.
  REQUIRE(box.python(
      "import zipfile, numpy as np, io\n"
      "buf = io.BytesIO(); np.save(buf, np.zeros(10)); small = buf.getvalue()\n"
      "for name, mib in [('bomb', 2000), ('claim', 10)]:\n"
      "  with zipfile.ZipFile(name + '.sklog.npz', 'w', zipfile.ZIP_DEFLATED) as z:\n"
      "    z.writestr('time.npy', small)\n"
      "    hdr = b\"{'descr': '<f8', 'fortran_order': False, 'shape': (250000000,), }\"\n"
      "    hdr = hdr + b' ' * (117 - len(hdr)) + b'\\n'\n"
      "    with z.open('q.npy', 'w', force_zip64=True) as f:\n"
      "        f.write(b'\\x93NUMPY\\x01\\x00' + len(hdr).to_bytes(2, 'little') + hdr)\n"
      "        chunk = bytes(1 << 20)\n"
      "        for _ in range(mib): f.write(chunk)\n"));
  CHECK(fs::file_size(box.root / "bomb.sklog.npz") < (2u << 20));
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"report", "bomb.sklog.npz", "--out", "b"},
        std::vector<std::string>{"export", "bomb.sklog.npz", "--format", "csv", "-o", "b.csv"}}) {
    // Its zip entry declares 2 GiB: refused before anything is inflated (a member declaring a
    // small size instead is held against its header's shape; statelog_file_test).
    const BoundedResult r = check_refused(
        box, args,
        "bomb.sklog.npz: q.npy: the zip entry declares 2097152128 bytes uncompressed, which "
        "makes 2097152336 bytes with the members before it, more than the 1073741824 bytes a "
        "log may hold");
    CHECK(r.seconds < 1.0);
    CHECK(r.peak_rss_kib < 100 * 1024);
  }
  // 10 MiB declared, but a header claiming 2 GB: refused from the header, before the data.
  const BoundedResult claim = check_refused(
      box, {"export", "claim.sklog.npz", "--format", "json", "-o", "c.json"},
      "claim.sklog.npz: q.npy: its header describes 2000000000 bytes of data (dtype '<f8', "
      "shape (250000000,)), more than the 1073741824 bytes a log may hold");
  CHECK(claim.seconds < 1.0);
  CHECK(claim.peak_rss_kib < 100 * 1024);
}

TEST_CASE("hostile: scenario and override TOML nested 10 000 deep is a located error",
          "[cli][hostile]") {
  const ParseSandbox box("nested");
  const std::string too_deep = "tables and arrays nested more than 64 levels deep";
  box.write("deep.toml", "x = " + std::string(10000, '[') + std::string(10000, ']') + "\n");
  check_refused(box, {"run", "deep.toml", "--out", "d"}, "deep.toml:1:69: " + too_deep);
  std::string header = "name = \"h\"\n[a";  // 10 000 dotted tables
  for (int i = 1; i < 10000; ++i)
    header += ".a";
  box.write("header.toml", header + "]\nx = 1\n");
  check_refused(box, {"run", "header.toml", "--out", "d"}, "header.toml:2:1: " + too_deep);
  std::string inline_tables = "kp = ";
  for (int i = 0; i < 10000; ++i)
    inline_tables += "{ a = ";
  box.write("gains.toml", "[controller]\n" + inline_tables + "\n");
  check_refused(box, {"run", "reach.toml", "--controller", "gains.toml", "--out", "d"},
                "gains.toml:2:" + std::to_string(6 + 6 * 63) + ": " + too_deep);
}

TEST_CASE("hostile: log metadata nested 10 000 deep is a located error", "[cli][hostile]") {
  if (!have_numpy()) {
    SKELARM_SKIP(kPython << " with numpy is needed to rewrite a log's metadata");
    return;
  }
  const ParseSandbox box("meta");
  const BoundedResult made =
      run_bounded({"run", "reach.toml", "--out", "r", "--no-render"}, box.root);
  REQUIRE(made.exit_code == 0);
  // The log again with 10 000 levels in [extra]: as arrays, and as a dotted header.
  REQUIRE(box.python(
      "import numpy as np\n"
      "src = np.load('r/run.sklog.npz')\n"
      "members = {k: src[k] for k in src.files}\n"
      "meta = str(members['__meta__'])\n"
      "lines = meta.count('\\n') + 1\n"
      "for name, extra in [('arrays', '\\n[extra.deep]\\nx = ' + '[' * 10000 + ']' * 10000),\n"
      "                    ('header', '\\n[extra' + '.a' * 10000 + ']\\nx = 1')]:\n"
      "    members['__meta__'] = np.array(meta + extra)\n"
      "    np.savez_compressed(name + '.sklog.npz', **members)\n"
      "open('lines.txt', 'w').write(str(lines))\n"));
  const int lines = std::stoi(skelarm::test::read_text(box.root / "lines.txt"));
  const std::string too_deep = "tables and arrays nested more than 64 levels deep";
  // [extra.deep] is level 2: the 63rd '[' of x is the 65th level.
  check_refused(box, {"export", "arrays.sklog.npz", "--format", "json", "-o", "a.json"},
                "arrays.sklog.npz: __meta__.npy: metadata at line " + std::to_string(lines + 2) +
                    ", column 67: " + too_deep);
  check_refused(box, {"report", "header.sklog.npz", "--out", "h"},
                "header.sklog.npz: __meta__.npy: metadata at line " + std::to_string(lines + 1) +
                    ", column 1: " + too_deep);
}
