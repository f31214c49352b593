#include "fruitmesh/core/dataset.hpp"

#include <charconv>
#include <cmath>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/file_io.hpp"

namespace fruitmesh {

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

CsvTable parse_csv(const std::string& text, const std::string& name) {
  if (text.find('\0') != std::string::npos) throw Error(name + ": binary data in a CSV file");
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, field_started = false;
  std::size_t line = 1;
  const auto end_field = [&] {
    record.push_back(std::move(field));
    field.clear();
    field_started = false;
  };
  const auto end_record = [&] {
    end_field();
    const bool blank = record.size() == 1 && record[0].empty();
    if (!blank) records.push_back(std::move(record));
    record.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        field += c;
      }
    } else if (c == '"' && !field_started) {
      quoted = field_started = true;
    } else if (c == ',') {
      end_field();
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      end_record();
      ++line;
    } else {
      field += c;
      field_started = true;
    }
  }
  if (quoted) throw Error(name + ": line " + std::to_string(line) + ": unterminated quoted field");
  if (field_started || !record.empty()) end_record();
  if (records.empty()) throw Error(name + ": empty CSV file (no header)");
  CsvTable table;
  table.header = std::move(records.front());
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != table.header.size()) {
      throw Error(name + ": row " + std::to_string(r) + " has " +
                  std::to_string(records[r].size()) + " fields, the header " +
                  std::to_string(table.header.size()));
    }
    table.rows.push_back(std::move(records[r]));
  }
  return table;
}

CsvTable read_csv(const std::filesystem::path& path) {
  const MappedFile file(path);
  if (file.bytes().empty()) throw_file_error(path, "empty file");
  return parse_csv(std::string(file.bytes()), path.string());
}

namespace {

void append_field(std::string& out, const std::string& field) {
  if (field.find_first_of(",\"\r\n") == std::string::npos) {
    out += field;
    return;
  }
  out += '"';
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

void append_record(std::string& out, const std::vector<std::string>& fields) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) out += ',';
    append_field(out, fields[i]);
  }
  out += '\n';
}

}  // namespace

std::string format_csv(const CsvTable& table) {
  std::string out;
  append_record(out, table.header);
  for (const auto& row : table.rows) append_record(out, row);
  return out;
}

void write_csv(const std::filesystem::path& path, const CsvTable& table) {
  write_file_atomically(path, format_csv(table));
}

double parse_number_field(const std::string& text, const std::string& where) {
  double value = 0;
  const char* first = text.data();
  const char* last = first + text.size();
  if (first != last && *first == '+') ++first;
  const auto [end, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || end != last || !std::isfinite(value)) {
    throw Error(where + ": '" + text + "' is not a number");
  }
  return value;
}

std::size_t parse_count_field(const std::string& text, const std::string& where, std::size_t max) {
  std::size_t value = 0;
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(text.data(), last, value);
  if (ec != std::errc() || end != last || value > max) {
    throw Error(where + ": '" + text + "' is not a whole number from 0 to " + std::to_string(max));
  }
  return value;
}

Manifest parse_manifest(const std::string& text, const std::filesystem::path& folder,
                        const std::string& name) {
  if (text.empty()) throw Error(name + ": empty file");
  const CsvTable table = parse_csv(text, name);
  const int file_col = table.column("file");
  const int mass_col = table.column("mass_g");
  if (file_col < 0 || mass_col < 0) {
    throw Error(name + ": manifest needs 'file' and 'mass_g' columns");
  }
  const int volume_col = table.column("volume_cm3");
  const int fruit_col = table.column("fruit_id");
  Manifest manifest;
  manifest.header = table.header;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const auto& fields = table.rows[r];
    const std::string where = name + ": row " + std::to_string(r + 1);
    ManifestRow row;
    if (fields[file_col].empty()) throw Error(where + ": empty 'file'");
    row.file = folder / fields[file_col];
    row.mass_g = parse_number_field(fields[mass_col], where + " mass_g");
    if (!(row.mass_g > 0)) throw Error(where + ": mass_g must be positive");
    if (volume_col >= 0 && !fields[volume_col].empty()) {
      row.volume_cm3 = parse_number_field(fields[volume_col], where + " volume_cm3");
      if (!(*row.volume_cm3 > 0)) throw Error(where + ": volume_cm3 must be positive");
    }
    if (fruit_col >= 0) row.fruit_id = fields[fruit_col];
    row.fields = fields;
    manifest.rows.push_back(std::move(row));
  }
  if (manifest.rows.empty()) throw Error(name + ": manifest lists no sample");
  return manifest;
}

Manifest read_manifest(const std::filesystem::path& path) {
  const MappedFile file(path);
  return parse_manifest(std::string(file.bytes()), path.parent_path(), path.string());
}

}  // namespace fruitmesh
