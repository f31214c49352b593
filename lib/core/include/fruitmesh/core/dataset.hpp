#pragma once
/// \file
/// Dataset manifests and result tables (docs/cli.md, "Conventions"): CSV with a header; a
/// manifest has the columns `file,mass_g`, then optional `volume_cm3,fruit_id,height_m,roll_deg`,
/// and `file` is relative to the manifest's folder. Other columns are kept and passed through.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fruitmesh {

/// A CSV table: a header and rows of the same width. Fields with commas, quotes or line
/// breaks are quoted as RFC 4180 says, on reading and on writing.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  /// Index of a column, or -1.
  int column(const std::string& name) const;
};

CsvTable parse_csv(const std::string& text, const std::string& name);
CsvTable read_csv(const std::filesystem::path& path);
std::string format_csv(const CsvTable& table);
void write_csv(const std::filesystem::path& path, const CsvTable& table);

/// One sample of a manifest.
struct ManifestRow {
  std::filesystem::path file;        ///< resolved against the manifest's folder
  double mass_g = 0;                 ///< true mass
  std::optional<double> volume_cm3;  ///< true volume, when known
  std::string fruit_id;              ///< empty when the manifest has no fruit_id column
  std::vector<std::string> fields;   ///< the row as written, for pass-through
};

struct Manifest {
  std::vector<std::string> header;
  std::vector<ManifestRow> rows;
};

/// Reads a manifest. Error (one line, naming file and row) for a missing `file` or `mass_g`
/// column, a short row, or a mass or volume that is not a positive number.
Manifest read_manifest(const std::filesystem::path& path);
/// The same from the manifest's text; `folder` resolves its files, `name` names it in errors.
Manifest parse_manifest(const std::string& text, const std::filesystem::path& folder,
                        const std::string& name);

/// Parses a number field; Error naming the table, row and column when it is not one.
double parse_number_field(const std::string& text, const std::string& where);
/// Parses a whole number in [0, max]; Error naming the table, row and column otherwise (a
/// sign, a fraction, an exponent or a value past `max`).
std::size_t parse_count_field(const std::string& text, const std::string& where, std::size_t max);

}  // namespace fruitmesh
