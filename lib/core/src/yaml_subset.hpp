#pragma once
// The part of YAML that camera files use, read into JSON: block mappings and sequences by
// indentation, flow sequences of scalars ([1, 2, 3]), plain and quoted scalars, comments and
// document markers. That covers `rostopic echo`, `ros2 topic echo` and camera_calibration's
// files; anything else (anchors, tags, multi-line scalars, flow mappings) is refused with the
// line it is on, never guessed at.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace fruitmesh::detail {

/// Parses `text`; throws Error "<name>: line N: ..." where it leaves the subset.
nlohmann::json parse_yaml_subset(std::string_view text, const std::string& name);

}  // namespace fruitmesh::detail
