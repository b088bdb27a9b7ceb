#pragma once
// An independent check of SVG output: python3's xml.etree parses the document (a real XML
// parser, so a malformed file fails here) and lists its elements in document order.

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace skelarm::render::test {

/// One element of a parsed SVG document.
struct SvgElement {
  std::string tag;                           ///< local name (namespace dropped)
  std::map<std::string, std::string> attrs;  ///< attribute values as parsed (entities undone)
  std::string text;                          ///< the element's own text
};

/// Result of parsing with python3: ok false (and the parser's message in `error`) when the
/// document is not well-formed XML or python3 is missing.
struct SvgParse {
  bool ok{false};
  std::string error;
  std::vector<SvgElement> elements;  ///< document order, the root first
};

/// Where python3 is (Debian's /usr/bin/python3), empty when missing.
inline std::string python3() {
  return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "";
}

/// Parses `svg` with python3 (which must exist). Attribute and text values are written
/// hex-encoded (after an 'x') by the script so any character survives the trip.
inline SvgParse parse_svg_with_python(const std::string& svg) {
  namespace fs = std::filesystem;
  static int n = 0;
  const fs::path dir = fs::temp_directory_path() /
                       ("skelarm_svg_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
  fs::create_directories(dir);
  std::ofstream(dir / "in.svg", std::ios::binary) << svg;
  std::ofstream(dir / "list.py") << R"py(import sys, xml.etree.ElementTree as ET
def h(s): return 'x' + (s or '').encode('utf-8').hex()
try:
    root = ET.parse(sys.argv[1]).getroot()
except ET.ParseError as e:
    print('ERROR', e); sys.exit(0)
for el in root.iter():
    tag = el.tag.split('}')[-1]
    print(' '.join([tag, h(el.text)] + [h(k) + '=' + h(v) for k, v in el.attrib.items()]))
)py";
  const std::string cmd = python3() + " " + (dir / "list.py").string() + " " +
                          (dir / "in.svg").string() + " > " + (dir / "out.txt").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream in(dir / "out.txt");
  const std::string out((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove_all(dir);
  SvgParse r;
  if (status != 0 || out.rfind("ERROR", 0) == 0) {
    r.error = out;
    return r;
  }
  auto unhex = [](const std::string& h) {
    std::string s;
    for (std::size_t i = 1; i + 1 < h.size(); i += 2)  // after the 'x' that keeps it non-empty
      s += static_cast<char>(std::stoi(h.substr(i, 2), nullptr, 16));
    return s;
  };
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    std::istringstream words(line);
    SvgElement e;
    std::string text;
    words >> e.tag >> text;
    e.text = unhex(text);
    for (std::string kv; words >> kv;) {
      const auto eq = kv.find('=');
      e.attrs[unhex(kv.substr(0, eq))] = unhex(kv.substr(eq + 1));
    }
    r.elements.push_back(std::move(e));
  }
  r.ok = true;
  return r;
}

/// The "x,y x,y …" of a points attribute as numbers.
inline std::vector<std::pair<double, double>> svg_points(const std::string& attr) {
  std::vector<std::pair<double, double>> pts;
  std::istringstream in(attr);
  for (std::string pair; in >> pair;) {
    const auto comma = pair.find(',');
    pts.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return pts;
}

}  // namespace skelarm::render::test
