#include "fruitmesh/weight/calibration.hpp"

#include <limits>
#include <sstream>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {

CalibrationSet calibration_set_from_results(const CsvTable& results, const std::string& name) {
  const auto need = [&](const char* column) {
    const int c = results.column(column);
    if (c < 0) throw Error(name + ": results lack the '" + std::string(column) + "' column");
    return c;
  };
  const int status = need("status"), mass = need("mass_g"), volume = need("volume_cm3_est"),
            depth = need("depth_m"), ax = need("aabb_x_m"), ay = need("aabb_y_m"),
            az = need("aabb_z_m"), height = need("fruit_height_m"), shape = need("shape");
  const int fruit = results.column("fruit_id");
  const int true_volume = results.column("volume_cm3");
  CalibrationSet set;
  for (std::size_t r = 0; r < results.rows.size(); ++r) {
    const auto& row = results.rows[r];
    if (row[status] != "ok") {
      ++set.skipped_errors;
      continue;
    }
    const std::string where = name + ": row " + std::to_string(r + 1);
    FruitFeatures f;
    f.volume_cm3 = parse_number_field(row[volume], where + " volume_cm3_est");
    f.depth_m = parse_number_field(row[depth], where + " depth_m");
    f.aabb_x_m = parse_number_field(row[ax], where + " aabb_x_m");
    f.aabb_y_m = parse_number_field(row[ay], where + " aabb_y_m");
    f.aabb_z_m = parse_number_field(row[az], where + " aabb_z_m");
    f.height_m = parse_number_field(row[height], where + " fruit_height_m");
    std::stringstream values(row[shape]);
    for (std::string v; std::getline(values, v, ';');)
      f.shape.push_back(parse_number_field(v, where + " shape"));
    set.features.push_back(std::move(f));
    set.mass_g.push_back(parse_number_field(row[mass], where + " mass_g"));
    set.fruit_ids.push_back(fruit >= 0 ? row[fruit] : std::string());
    set.true_volume_cm3.push_back(true_volume >= 0 && !row[true_volume].empty()
                                      ? parse_number_field(row[true_volume], where + " volume_cm3")
                                      : std::numeric_limits<double>::quiet_NaN());
  }
  if (set.features.empty()) throw Error(name + ": no sample with status ok");
  return set;
}

}  // namespace fruitmesh
