#pragma once
/// @file The robot part of a document, for the loaders of skelarm::io (internal).

#include "engine/io/detail/table_reader.hpp"
#include "engine/io/robot_file.hpp"
#include "engine/io/scenario.hpp"

namespace skelarm::io::detail {

/// Reads and consumes the robot keys of the document root — `skeleton`, or the legacy
/// top-level `base_length` / `link` — leaving every other key to the caller, who finishes (or
/// ignores the rest of) `root`. The result is in file units (limits and q0 in degrees, q0
/// absent where a link has none) and is known to build an ArmModel. Throws InputError when
/// there is no robot, when both layouts are mixed, and on any bad or unknown key inside it.
SkeletonSpec read_skeleton(TableReader& root);

/// read_skeleton, built into the arm (radians, no gravity) with each link's q0 (0 if none).
RobotFile read_robot(TableReader& root);

}  // namespace skelarm::io::detail
