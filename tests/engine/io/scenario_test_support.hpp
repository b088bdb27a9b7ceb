#pragma once
// Helpers shared by the scenario-file tests (tests/io/scenario_*_test.cpp).

#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/io/input_error.hpp"
#include "engine/io/scenario_file.hpp"

namespace skelarm::test {

/// The task settings of `s` as alternative T (std::bad_variant_access when it is another).
template <class T>
T& task_of(Scenario& s) {
  return std::get<T>(s.task.settings);
}
template <class T>
const T& task_of(const Scenario& s) {
  return std::get<T>(s.task.settings);
}
/// The controller settings of `s` as alternative T.
template <class T>
T& controller_of(Scenario& s) {
  return std::get<T>(s.controller.settings);
}
template <class T>
const T& controller_of(const Scenario& s) {
  return std::get<T>(s.controller.settings);
}
/// task.file of a recorded task (the test fails on another task).
inline const std::string& task_file(const Scenario& s) {
  const std::string* file = recording_file(s.task);
  REQUIRE(file != nullptr);
  return *file;
}

/// The full what() of the InputError that parsing `text` as "bad.toml" throws.
inline std::string scenario_error(const std::string& text) {
  try {
    (void)io::parse_scenario(text, "bad.toml");
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

/// A two-link robot in the [skeleton] layout: lines 1-10, the next line is 11.
inline const std::string kTwoLinks = R"([skeleton]
[[skeleton.link]]
length = 1.0
mass = 1.0
inertia = 0.1

[[skeleton.link]]
length = 0.8
mass = 0.8
inertia = 0.05
)";

/// kTwoLinks, then [task] (line 11) with `task_body` from line 12 on, then
/// [controller] type = "joint_pd".
inline std::string with_task(const std::string& task_body) {
  return kTwoLinks + "[task]\n" + task_body + "[controller]\ntype = \"joint_pd\"\n";
}

/// A minimal valid reaching scenario (17 lines); appended text starts at line 18.
inline const std::string kMinimal = kTwoLinks + R"(
[task]
type = "reaching"
target = [0.5, 1.0]

[controller]
type = "computed_torque"
)";

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

/// A fresh folder under the system temporary directory, removed with its contents.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("skelarm-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace skelarm::test
