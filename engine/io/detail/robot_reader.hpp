#pragma once
/// @file The robot part of a document, for the loaders of skelarm::io (internal).

#include "engine/io/detail/table_reader.hpp"
#include "engine/io/robot_file.hpp"

namespace skelarm::io::detail {

/// Reads and consumes the robot keys of the document root — `skeleton`, or the legacy
/// top-level `base_length` / `link` — leaving every other key to the caller, who finishes (or
/// ignores the rest of) `root`. Throws InputError when there is no robot, when both layouts
/// are mixed, and on any bad or unknown key inside the robot.
RobotFile read_robot(TableReader& root);

}  // namespace skelarm::io::detail
