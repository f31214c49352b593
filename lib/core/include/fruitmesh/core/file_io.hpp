#pragma once
/// \file
/// Whole-file reads and atomic writes. Every file fruitmesh writes goes through
/// write_file_atomically: a failed run leaves no partial file and never damages an existing one.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace fruitmesh {

/// A read-only view of a whole file, so that readers can check header counts against the real
/// size before they allocate anything, however large the file: read into memory up to 64 MiB,
/// memory-mapped beyond.
class MappedFile {
 public:
  /// Throws Error if the file does not exist, is a directory or cannot be read.
  explicit MappedFile(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  std::string_view bytes() const { return {data_, size_}; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::unique_ptr<char[]> owned_;  // the bytes of a file read into memory; null when mapped
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

/// Writes `bytes` to a temporary file beside `path`, flushes it to disk and renames it over
/// `path`. On any failure the temporary file is removed and Error is thrown.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

/// FNV-1a (64 bits) of the bytes.
std::uint64_t fnv1a_hash(std::string_view bytes);
/// fnv1a_hash of the file's bytes: what a cache records of the file it was made from. Error as
/// MappedFile.
std::uint64_t file_hash(const std::filesystem::path& path);

/// Lower-case file extension without the dot ("PLY" -> "ply"); empty when there is none.
std::string lowercase_extension(const std::filesystem::path& path);

}  // namespace fruitmesh
