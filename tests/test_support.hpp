#pragma once
/// @file Everything the io, render, report and cli suites share: the JSON-free helpers
/// (support/common.hpp) and the nlohmann-based fixture readers (support/json_support.hpp).
/// Engine tests include support/common.hpp and support/reference_fixture.hpp instead, so they
/// build without any JSON package.

#include "support/common.hpp"
#include "support/json_support.hpp"
