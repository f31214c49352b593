#include "fruitmesh/report/report.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <optional>
#include <sstream>

#include "fruitmesh/core/error.hpp"
#include "fruitmesh/core/mesh_io.hpp"
#include "fruitmesh/report/render.hpp"
#include "fruitmesh/report/svg.hpp"
#include "fruitmesh/weight/calibration.hpp"
#include "fruitmesh/weight/evaluation.hpp"

namespace fruitmesh::report {
namespace {

// The page's look and its two behaviours: a click on a column head sorts the table by it
// (numbers as numbers), a click on a row shows every field of the row in the detail panel.
constexpr const char* kStyle = R"(
body{font-family:sans-serif;margin:24px;color:#222;max-width:1120px}
h1{font-size:22px}h2{font-size:17px;margin-top:28px}
.plots{display:flex;flex-wrap:wrap;gap:12px}
.plot{border:1px solid #ddd;background:#fff}
table{border-collapse:collapse;font-size:12px;margin:8px 0}
th,td{border:1px solid #ccc;padding:3px 6px;text-align:right}
th{background:#f0f0f0;cursor:pointer;user-select:none}
td.text,th.text{text-align:left}
tr.selected td{background:#fff3c4}
#detail{position:sticky;bottom:0;background:#fafafa;border:1px solid #bbb;padding:8px;font-size:12px;display:none;max-height:40vh;overflow:auto}
.note{color:#555;font-size:12px}
)";

constexpr const char* kScript = R"(
for (const table of document.querySelectorAll('table.sortable')) {
  const heads = table.tHead.rows[0].cells;
  for (let c = 0; c < heads.length; ++c) {
    heads[c].addEventListener('click', () => {
      const body = table.tBodies[0];
      const rows = Array.from(body.rows);
      const up = heads[c].dataset.order !== 'up';
      for (const h of heads) delete h.dataset.order;
      heads[c].dataset.order = up ? 'up' : 'down';
      const key = r => { const t = r.cells[c].textContent; const v = parseFloat(t); return isNaN(v) ? t : v; };
      rows.sort((a, b) => { const x = key(a), y = key(b); const o = x < y ? -1 : x > y ? 1 : 0; return up ? o : -o; });
      for (const r of rows) body.appendChild(r);
    });
  }
  for (const row of table.tBodies[0].rows) {
    row.addEventListener('click', () => {
      for (const r of table.querySelectorAll('tr.selected')) r.classList.remove('selected');
      row.classList.add('selected');
      const detail = document.getElementById('detail');
      const fields = JSON.parse(row.dataset.fields);
      detail.innerHTML = '<b>' + table.dataset.title + '</b><table>' +
        Object.entries(fields).map(([k, v]) => '<tr><th class="text">' + k + '</th><td class="text">' +
          String(v).replace(/&/g,'&amp;').replace(/</g,'&lt;') + '</td></tr>').join('') + '</table>';
      detail.style.display = 'block';
    });
  }
}
)";

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

/// The field as a finite number, or none (text, empty, out of range, NaN or infinite).
std::optional<double> finite_number(const std::string& s) {
  double v = 0;
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (error != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

/// A sortable table whose rows carry every field (`fields`, name -> text) for the drill-down.
/// `html_cells`, when given, holds one more cell per row, already HTML (a picture), under the
/// last name of `header`.
std::string table_html(const std::string& id, const std::string& title,
                       const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows,
                       const std::vector<nlohmann::ordered_json>& fields,
                       const std::vector<std::string>& html_cells = {}) {
  std::ostringstream s;
  s << "<table class=\"sortable\" id=\"" << id << "\" data-title=\"" << escape(title)
    << "\"><thead><tr>";
  for (const std::string& h : header) s << "<th>" << escape(h) << "</th>";
  s << "</tr></thead><tbody>";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    // Invalid UTF-8 in a user's field is replaced, not a reason to fail the page.
    s << "<tr data-fields=\""
      << escape(fields[r].dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace))
      << "\">";
    for (const std::string& cell : rows[r]) {
      s << "<td" << (finite_number(cell) ? "" : " class=\"text\"") << ">" << escape(cell)
        << "</td>";
    }
    if (!html_cells.empty()) s << "<td class=\"text\">" << html_cells[r] << "</td>";
    s << "</tr>";
  }
  s << "</tbody></table>";
  return s.str();
}

std::string page(const std::string& title, const std::string& body) {
  std::ostringstream s;
  s << "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escape(title)
    << "</title><style>" << kStyle << "</style></head><body><h1>" << escape(title) << "</h1>"
    << body << "<div id=\"detail\"></div><script>" << kScript << "</script></body></html>\n";
  return s.str();
}

/// The volume error (evaluate's relative_error_stats) over the rows given that have an
/// estimate; rows without a true volume are skipped by it.
ErrorStats volume_error(const std::vector<double>& estimate, const std::vector<double>& truth,
                        const std::vector<std::size_t>& rows) {
  std::vector<double> e, t;
  for (std::size_t i : rows) {
    if (std::isfinite(estimate[i])) {
      e.push_back(estimate[i]);
      t.push_back(truth[i]);
    }
  }
  return relative_error_stats(e, t);
}

/// The volume error's mean and sd per distinct value of `key` (numbers sorted), as bar groups.
std::vector<BarGroup> error_by(const std::vector<std::string>& key,
                               const std::vector<double>& estimate,
                               const std::vector<double>& truth) {
  std::map<double, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < key.size(); ++i) {
    if (const std::optional<double> k = finite_number(key[i])) groups[*k].push_back(i);
  }
  std::vector<BarGroup> out;
  for (const auto& [k, rows] : groups) {
    const ErrorStats e = volume_error(estimate, truth, rows);
    if (e.samples == 0) continue;
    char label[32];
    std::snprintf(label, sizeof label, "%g", k);
    out.push_back({label, {100 * e.mean}, {100 * e.sd}});
  }
  return out;
}

}  // namespace

std::string results_page(const CsvTable& t, const std::string& name) {
  for (const char* column : {"file", "mass_g", "volume_cm3_est", "status"}) {
    if (t.column(column) < 0) {
      throw Error(name + ": not a batch results table (no column '" + std::string(column) + "')");
    }
  }
  const auto col = [&](const char* c) { return t.column(c); };
  const auto value = [&](const std::vector<std::string>& row, const char* c) -> std::string {
    return col(c) < 0 ? std::string() : row[static_cast<std::size_t>(col(c))];
  };
  const auto num = [&](const std::vector<std::string>& row, const char* c) {
    const std::string v = value(row, c);
    return finite_number(v).value_or(NAN);
  };
  std::vector<double> truth, estimate, error;
  std::vector<std::string> heights, rolls, labels;
  std::size_t ok = 0;
  for (const auto& row : t.rows) {
    ok += value(row, "status") == "ok";
    truth.push_back(num(row, "volume_cm3"));
    estimate.push_back(value(row, "status") == "ok" ? num(row, "volume_cm3_est") : NAN);
    error.push_back(estimate.back() / truth.back() - 1);
    heights.push_back(value(row, "height_m"));
    rolls.push_back(value(row, "roll_deg"));
    labels.push_back(value(row, "file"));
  }
  std::vector<std::size_t> every_row(t.rows.size());
  std::iota(every_row.begin(), every_row.end(), std::size_t{0});
  const ErrorStats overall = volume_error(estimate, truth, every_row);
  std::ostringstream b;
  b << "<p class=\"note\">" << escape(name) << ": " << t.rows.size() << " samples, " << ok
    << " ok, " << t.rows.size() - ok << " errors";
  if (overall.samples > 0) {
    b << "; volume error " << fixed(100 * overall.mean, 2) << "% (sd " << fixed(100 * overall.sd, 2)
      << "%) over " << overall.samples << " samples with a true volume";
  }
  b << ".</p><h2>Volume</h2><div class=\"plots\">";
  const std::vector<std::string> colours = palette(8);
  if (overall.samples > 0) {
    b << scatter_svg({"Estimated against true volume", "true volume (cm^3)", "estimated (cm^3)"},
                     {{"samples", colours[0], truth, estimate, labels}}, {{"y = x", "#888", 1, 0}});
    const auto by_height = error_by(heights, estimate, truth);
    if (!by_height.empty()) {
      b << bars_svg({"Volume error by camera height (mean, sd)", "height (m)", "error (%)"},
                    {"error"}, {colours[1]}, by_height);
    }
    const auto by_roll = error_by(rolls, estimate, truth);
    if (!by_roll.empty()) {
      b << bars_svg({"Volume error by roll (mean, sd)", "roll (deg)", "error (%)"}, {"error"},
                    {colours[2]}, by_roll);
    }
  }
  b << "</div>";

  // Paper 000's weight models, fitted on one half and tested on the other (evaluate's way).
  try {
    const CalibrationSet set = calibration_set_from_results(t, name);
    const bool by_fruit = std::none_of(set.fruit_ids.begin(), set.fruit_ids.end(),
                                       [](const std::string& id) { return id.empty(); });
    const Split split =
        split_samples(by_fruit ? SplitKind::kFruit : SplitKind::kAlternate, set.fruit_ids);
    std::vector<ScatterSeries> predictions;
    std::vector<std::string> models;
    std::vector<BarGroup> pcw_groups;
    for (double tol : kPcwTolerances) pcw_groups.push_back({fixed(tol, 2), {}, {}});
    std::vector<std::string> skipped;
    for (WeightModelKind kind : all_weight_model_kinds()) {
      try {
        const ModelEvaluation e = evaluate_model(kind, set, split);
        ScatterSeries series{
            weight_model_name(kind), colours[models.size() % colours.size()], {}, {}, {}};
        for (std::size_t k = 0; k < e.test.size(); ++k) {
          series.x.push_back(set.mass_g[e.test[k]]);
          series.y.push_back(e.predicted_g[k]);
        }
        predictions.push_back(std::move(series));
        for (std::size_t k = 0; k < e.pcw.size(); ++k) pcw_groups[k].values.push_back(e.pcw[k]);
        models.emplace_back(weight_model_name(kind));
      } catch (const Error& e) {
        skipped.push_back(std::string(weight_model_name(kind)) + " (" + e.what() + ")");
      }
    }
    b << "<h2>Weight models (fitted on one half, tested on the other, split by "
      << (by_fruit ? "fruit" : "alternate samples") << ")</h2><div class=\"plots\">";
    b << scatter_svg({"Predicted against true mass (test half)", "true mass (g)", "predicted (g)"},
                     predictions, {{"y = x", "#888", 1, 0}});
    std::vector<ScatterSeries> mass_volume{{"samples", colours[0], {}, {}, {}}};
    for (std::size_t i = 0; i < set.features.size(); ++i) {
      mass_volume[0].x.push_back(set.features[i].volume_cm3);
      mass_volume[0].y.push_back(set.mass_g[i]);
    }
    std::vector<ReferenceLine> fits;
    try {
      const WeightModel m1 = fit_weight_model(WeightModelKind::kMethod1, set.features, set.mass_g);
      fits.push_back({"method1: m = k V, k = " + fixed(m1.coefficients.front(), 4), colours[1],
                      m1.coefficients.front(), 0});
    } catch (const Error&) {
    }
    b << scatter_svg({"Mass against estimated volume", "estimated volume (cm^3)", "mass (g)"},
                     mass_volume, fits);
    b << bars_svg({"PCW: share within each tolerance (paper 000 Fig. 8)", "tolerance", "PCW"},
                  models, colours, pcw_groups);
    b << "</div>";
    if (!skipped.empty()) {
      b << "<p class=\"note\">Not fitted: ";
      for (std::size_t k = 0; k < skipped.size(); ++k) b << (k ? "; " : "") << escape(skipped[k]);
      b << "</p>";
    }
  } catch (const Error& e) {
    b << "<h2>Weight models</h2><p class=\"note\">Not fitted: " << escape(e.what()) << "</p>";
  }

  std::vector<std::string> header = {"file",   "fruit_id",   "height_m",       "roll_deg",
                                     "mass_g", "volume_cm3", "volume_cm3_est", "error_%",
                                     "status", "ms"};
  std::vector<std::vector<std::string>> rows;
  std::vector<nlohmann::ordered_json> fields;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const auto& row = t.rows[r];
    rows.push_back({value(row, "file"), value(row, "fruit_id"), value(row, "height_m"),
                    value(row, "roll_deg"), value(row, "mass_g"), value(row, "volume_cm3"),
                    fixed(estimate[r], 3), fixed(100 * error[r], 2), value(row, "status"),
                    fixed(num(row, "ms"), 1)});
    nlohmann::ordered_json f;
    for (std::size_t c = 0; c < t.header.size(); ++c) f[t.header[c]] = row[c];
    fields.push_back(std::move(f));
  }
  b << "<h2>Samples</h2><p class=\"note\">Click a column to sort, a row to see all its fields.</p>"
    << table_html("samples", "Sample", header, rows, fields);
  return page("fruitmesh report: " + name, b.str());
}

/// The picture of a strategy's mesh `file` in compare's `meshes_dir`, found as written (from
/// the working directory) or else beside the JSON; a note in its place when it cannot be read.
std::string mesh_render_cell(const std::string& meshes_dir, const std::string& file,
                             const std::filesystem::path& json_dir, const std::string& method) {
  std::filesystem::path path = std::filesystem::path(meshes_dir) / file;
  if (path.is_relative() && !std::filesystem::exists(path) && !json_dir.empty()) {
    path = json_dir / path;
  }
  try {
    const RenderParams params;
    return png_svg(render_mesh_png(read_mesh(path).mesh, params), params.size_px, method);
  } catch (const Error& e) {
    return "<span class=\"note\">" + escape(e.what()) + "</span>";
  }
}

std::string compare_page(const nlohmann::json& j, const std::string& name,
                         const std::filesystem::path& json_dir) {
  if (!j.is_object() || !j.contains("strategies") || !j["strategies"].is_array()) {
    throw Error(name + ": not compare's JSON (no 'strategies')");
  }
  const std::string meshes_dir = j.contains("meshes_dir") && j["meshes_dir"].is_string()
                                     ? j["meshes_dir"].get<std::string>()
                                     : std::string();
  std::vector<std::string> renders;
  const bool manifest = j.contains("manifest");
  std::ostringstream b;
  const std::vector<std::string> colours = palette(8);
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<nlohmann::ordered_json> fields;
  std::vector<BarGroup> groups;
  const auto text = [](const nlohmann::json& v, int digits, double scale = 1.0) {
    return v.is_number() ? fixed(v.get<double>() * scale, digits)
                         : std::string(v.is_string() ? v.get<std::string>() : "");
  };
  for (const auto& s : j["strategies"]) {
    if (!s.is_object() || !s.contains("method"))
      throw Error(name + ": a strategy without a method");
    fields.push_back(s);
    if (!meshes_dir.empty()) {
      const nlohmann::json& mesh = s.value("mesh", nlohmann::json());
      renders.push_back(mesh.is_string() ? mesh_render_cell(meshes_dir, mesh.get<std::string>(),
                                                            json_dir, text(s["method"], 0))
                                         : std::string("<span class=\"note\">no mesh</span>"));
    }
    if (manifest) {
      rows.push_back({text(s["method"], 0), text(s.value("ok", nlohmann::json()), 0),
                      text(s.value("watertight_rate", nlohmann::json()), 3),
                      text(s.value("bias", nlohmann::json()), 2, 100),
                      text(s.value("spread", nlohmann::json()), 2, 100),
                      text(s.value("mean_abs_rel_error", nlohmann::json()), 2, 100),
                      text(s.value("median_ms", nlohmann::json()), 1),
                      text(s.value("mean_vertices", nlohmann::json()), 0)});
      if (s.value("bias", nlohmann::json()).is_number()) {
        groups.push_back({s["method"].get<std::string>(),
                          {100 * s["bias"].get<double>()},
                          {100 * s.value("spread", 0.0)}});
      }
    } else {
      rows.push_back({text(s["method"], 0), text(s.value("status", nlohmann::json()), 0),
                      text(s.value("volume_cm3", nlohmann::json()), 3),
                      text(s.value("rel_error", nlohmann::json()), 2, 100),
                      s.value("watertight", false) ? "yes" : "no",
                      text(s.value("vertices", nlohmann::json()), 0),
                      text(s.value("ms", nlohmann::json()), 1)});
      if (s.value("volume_cm3", nlohmann::json()).is_number()) {
        groups.push_back({s["method"].get<std::string>(), {s["volume_cm3"].get<double>()}, {}});
      }
    }
  }
  if (manifest) {
    header = {"method",   "ok",         "watertight", "bias_%",
              "spread_%", "mean_abs_%", "median_ms",  "vertices"};
    b << "<p class=\"note\">" << escape(j.value("manifest", name)) << ": " << j.value("samples", 0)
      << " samples; truth: " << escape(j.value("truth", std::string("none")))
      << ".</p><div class=\"plots\">"
      << bars_svg({"Bias and spread of each strategy", "strategy", "volume error (%)"},
                  {"bias (whisker: sd)"}, {colours[0]}, groups)
      << "</div>";
  } else {
    header = {"method", "status", "volume_cm3", "error_%", "watertight", "vertices", "ms"};
    b << "<p class=\"note\">" << escape(j.value("input", name)) << "</p><div class=\"plots\">"
      << bars_svg({"Volume of each strategy", "strategy", "volume (cm^3)"}, {"volume"},
                  {colours[0]}, groups)
      << "</div>";
  }
  b << "<h2>Strategies</h2>";
  if (!meshes_dir.empty()) {
    header.push_back("mesh");
    b << "<p class=\"note\">Each mesh in the camera frame turned " << RenderParams().tilt_deg
      << " degrees about its x axis, shaded by how its faces meet the eye (dark: the inside of "
         "an open mesh)"
      << (manifest && j.contains("mesh_sample") && j["mesh_sample"].is_string()
              ? "; the meshes of sample " + escape(j["mesh_sample"].get<std::string>())
              : std::string())
      << ".</p>";
  }
  b << table_html("strategies", "Strategy", header, rows, fields, renders);
  return page("fruitmesh report: " + name, b.str());
}

std::string register_page(const nlohmann::json& j, const std::string& name) {
  if (!j.is_object() || !j.contains("objects") || !j["objects"].is_array()) {
    throw Error(name + ": not register's JSON (no 'objects')");
  }
  const std::vector<std::string> colours = palette(8);
  // The poses seen from the camera: each object's centre (x right, y down as in the image) and
  // its long axis, numbered by pick order.
  std::vector<ScatterSeries> centres{{"centres, numbered in pick order", "#000", {}, {}, {}, true}};
  std::vector<std::string> header = {"pick_order", "template", "x_mm",           "y_mm",
                                     "z_mm",       "beta_deg", "psi_deg",        "omega_deg",
                                     "fitness",    "rmse_mm",  "spin_sigma_deg", "support"};
  std::vector<std::vector<std::string>> rows;
  std::vector<nlohmann::ordered_json> fields;
  std::vector<Segment> axes;
  std::map<std::string, std::pair<std::array<double, 3>, double>> templates;  // long axis, diameter
  for (const auto& t : j.value("templates", nlohmann::json::array())) {
    const auto a = t.value("long_axis", nlohmann::json::array());
    if (t.contains("file") && a.size() == 3) {
      templates[t["file"].get<std::string>()] = {
          {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}, t.value("diameter_m", 0.1)};
    }
  }
  for (const auto& o : j["objects"]) {
    const auto p = o.value("position_mm", nlohmann::json::array());
    const auto T = o.value("T_camera_model", nlohmann::json::array());
    const auto found = templates.find(o.value("template", std::string()));
    if (found != templates.end() && T.size() == 4 && p.size() == 3) {
      // The long axis turned into the camera frame, drawn over a third of the template's
      // diameter each way from the centre.
      const auto& [axis, diameter] = found->second;
      double d[2] = {0, 0};
      for (std::size_t r = 0; r < 2; ++r) {
        for (std::size_t c = 0; c < 3; ++c) d[r] += T[r][c].get<double>() * axis[c];
      }
      const double half = diameter * 1e3 / 3;
      const double x = p[0].get<double>(), y = -p[1].get<double>();
      axes.push_back({x - half * d[0], y + half * d[1], x + half * d[0], y - half * d[1],
                      colours[axes.size() % colours.size()]});
    }
    const auto e = o.value("euler_deg", nlohmann::json::array());
    if (p.size() != 3 || e.size() != 3)
      throw Error(name + ": an object without position_mm or euler_deg");
    centres[0].x.push_back(p[0].get<double>());
    centres[0].y.push_back(-p[1].get<double>());
    centres[0].labels.push_back("#" + std::to_string(o.value("pick_order", 0)));
    rows.push_back(
        {std::to_string(o.value("pick_order", 0)), o.value("template", std::string()),
         fixed(p[0].get<double>(), 1), fixed(p[1].get<double>(), 1), fixed(p[2].get<double>(), 1),
         fixed(e[0].get<double>(), 1), fixed(e[1].get<double>(), 1), fixed(e[2].get<double>(), 1),
         fixed(o.value("fitness", NAN), 3), fixed(o.value("rmse_mm", NAN), 2),
         o.contains("axis_ambiguity") ? fixed(o["axis_ambiguity"].value("sigma_deg", NAN), 1) : "",
         o.value("support", std::string())});
    fields.push_back(o);
  }
  std::ostringstream b;
  b << "<p class=\"note\">" << escape(j.value("scene", name)) << ": " << rows.size() << " objects, "
    << escape(j.value("frame", std::string("camera"))) << " frame.</p><div class=\"plots\">"
    << scatter_svg({"Centres and long axes seen from the camera", "x (mm)", "-y (mm)"}, centres, {},
                   axes)
    << "</div>"
    << "<h2>Objects</h2>" << table_html("objects", "Object", header, rows, fields);
  return page("fruitmesh report: " + name, b.str());
}

}  // namespace fruitmesh::report
