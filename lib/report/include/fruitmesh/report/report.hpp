#pragma once
/// \file
/// `fruitmesh report`: one self-contained HTML page (inline SVG and script, no network) of a
/// batch results table (paper 000's plots: estimated against true volume, each weight model's
/// predictions against the truth on a fit/test split as Figs. 4-7, PCW bars as Fig. 8, the
/// volume error by camera height and roll), of `compare --json` (the strategies), or of
/// `register --json` (the poses seen from the camera and their table). Tables sort by a click
/// on a column; a click on a row shows the row whole.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "fruitmesh/core/dataset.hpp"

namespace fruitmesh::report {

/// The page of a batch results table. Error naming `name` when it lacks the batch columns.
std::string results_page(const CsvTable& results, const std::string& name);
/// The page of compare's JSON (one view or a manifest). Error when it is not compare's. When the
/// JSON names a `meshes_dir` (compare --meshes), each strategy's mesh is drawn in its row; a
/// relative directory is looked for from the working directory, then in `json_dir`.
std::string compare_page(const nlohmann::json& compare, const std::string& name,
                         const std::filesystem::path& json_dir = {});
/// The page of register's JSON. Error when it is not register's.
std::string register_page(const nlohmann::json& registration, const std::string& name);

}  // namespace fruitmesh::report
