#pragma once
/// \file
/// The one error type of fruitmesh (docs/architecture.md, "Errors"): bad input throws
/// fruitmesh::Error with the file and what is wrong; algorithm outcomes are fields of result
/// structs instead.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fruitmesh {

/// Bad input or usage: a file that cannot be read, a malformed header, or geometry from which
/// a function asked for one result cannot make it (functions that try several strategies or
/// judge a mesh report such outcomes instead: docs/architecture.md, "Errors").
/// The message is one line, written for the user ("cloud.ply: truncated vertex data").
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws an Error whose message is "<file>: <what>".
[[noreturn]] void throw_file_error(const std::filesystem::path& file, std::string_view what);

}  // namespace fruitmesh
