#pragma once
/// @file Debian's chromium, headless and offline, for the tests of pages and pictures a browser
/// shows: a DOM dump or a screenshot of one local file in a fresh profile folder.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace skelarm::test {

/// Where the browser is; a test skips (SKELARM_SKIP) when it is absent.
inline constexpr const char* kChromium = "/usr/bin/chromium";
/// Virtual time the browser lets a page run (ms): loading data: images and the load event take
/// far less; probe scripts wait 500 ms of it.
inline constexpr int kChromiumVirtualTimeMs = 3000;
/// Wall-clock limit of one browser run (s); a normal run takes about one second.
inline constexpr int kChromiumTimeoutS = 60;

/// What one browser run gave.
struct Browser {
  int exit_code{-1};
  std::string dom;  ///< --dump-dom output
  std::string log;  ///< stderr with --enable-logging=stderr
};

/// `s` in single quotes for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s)
    out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// A file: URL of `file`, with every byte outside A–Z a–z 0–9 - . _ ~ / percent-encoded.
inline std::string file_url(const std::filesystem::path& file) {
  static const char* hex = "0123456789ABCDEF";
  std::string url = "file://";
  for (const char ch : std::filesystem::absolute(file).generic_string()) {
    const unsigned char c = static_cast<unsigned char>(ch);
    const bool plain = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                       c == '-' || c == '.' || c == '_' || c == '~' || c == '/';
    if (plain) {
      url += ch;
    } else {
      url += '%';
      url += hex[c >> 4];
      url += hex[c & 15];
    }
  }
  return url;
}

/// Runs headless chromium on `page` with `mode` ("--dump-dom" or "--screenshot=…") and a
/// `window` ("1280,2400") at device scale 1, in a fresh profile folder beside the page, so no
/// state is shared between runs.
inline Browser run_chromium(const std::filesystem::path& page, const std::string& mode,
                            const std::string& window = "1280,2400") {
  namespace fs = std::filesystem;
  static int run = 0;
  const fs::path work = page.parent_path() / ("chromium_" + std::to_string(run++));
  fs::create_directories(work / "profile");
  const std::string cmd =
      "timeout " + std::to_string(kChromiumTimeoutS) + " " + kChromium +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
      " --disable-background-networking --disable-component-update --disable-sync"
      " --hide-scrollbars --force-device-scale-factor=1 --user-data-dir=" +
      shell_quote((work / "profile").string()) +
      " --virtual-time-budget=" + std::to_string(kChromiumVirtualTimeMs) +
      " --enable-logging=stderr --v=0 --window-size=" + window + " " + mode + " " +
      shell_quote(file_url(page)) + " > " + shell_quote((work / "dom.html").string()) + " 2> " +
      shell_quote((work / "log.txt").string());
  const int status = std::system(cmd.c_str());
  auto read = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  Browser b;
  b.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  b.dom = read(work / "dom.html");
  b.log = read(work / "log.txt");
  return b;
}

}  // namespace skelarm::test
