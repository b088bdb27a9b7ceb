#pragma once
/// @file Reading the robot ([skeleton] section, or the legacy flat layout) of a TOML file.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "engine/base/units.hpp"
#include "engine/io/input_error.hpp"
#include "engine/model/arm_model.hpp"

namespace skelarm::io {

/// Degrees to radians exactly as numpy.deg2rad: deg · (π / 180).
using skelarm::deg2rad;
/// Element-wise deg2rad.
Eigen::VectorXd deg2rad(const std::vector<double>& deg);

/// The robot of a file: the arm (SI, radians) and each link's legacy start angle.
struct RobotFile {
  ArmModel arm;
  /// Per-link `q0` in degrees as written in the file (0 where a link has none); one per joint.
  std::vector<double> q0_deg;

  /// q0_deg in radians.
  Eigen::VectorXd q0() const { return deg2rad(q0_deg); }
  bool operator==(const RobotFile&) const = default;
};

/// Read the robot of a TOML file: [skeleton] with base_length (m, default 0) and
/// [[skeleton.link]] (length, mass, inertia, com or rgx/rgy, limits or qmin/qmax in degrees,
/// q0 in degrees), or the legacy flat layout (top-level base_length and [[link]]). Other
/// top-level sections ([initial], [task], …) are not read (nor checked); unknown keys inside
/// the robot are errors. Throws InputError ("file:line:column: key.path: …") on bad input.
RobotFile load_robot_file(const std::filesystem::path& file);
/// As load_robot_file, from text; `source_name` is the file name messages use.
RobotFile parse_robot_file(std::string_view toml_text, const std::string& source_name);

/// load_robot_file(file).arm.
ArmModel load_robot(const std::filesystem::path& file);
/// parse_robot_file(toml_text, source_name).arm.
ArmModel parse_robot(std::string_view toml_text, const std::string& source_name);

}  // namespace skelarm::io
