// fruitmesh report as a user opens it: a batch's, compare's and register's pages hold their
// plots and tables, need no network, and render in headless Chromium to a picture that is
// not blank.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "fruitmesh/core/dataset.hpp"
#include "fruitmesh/core/png.hpp"
#include "test_support.hpp"

namespace fruitmesh {
namespace {

using test::run_command;

/// Debian's Chromium (scripts/install-deps.sh installs it): headless, without the sandbox
/// that a root CI runner cannot use.
const std::string kChromium = "chromium --headless --no-sandbox --disable-gpu --hide-scrollbars";

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// The page as Chromium's DOM after its script ran, and a screenshot's distinct colours.
struct Rendered {
  std::string dom;
  std::size_t colours = 0;
};

Rendered render(const std::filesystem::path& html, const test::TempDir& dir) {
  Rendered out;
  const std::string url = "file://" + html.string();
  const std::string dom = (dir / "dom.html").string();
  EXPECT_EQ(
      std::system((kChromium + " --dump-dom '" + url + "' > '" + dom + "' 2>/dev/null").c_str()),
      0);
  out.dom = test::read_text(dom);
  const std::string png = (dir / "shot.png").string();
  EXPECT_EQ(std::system((kChromium + " --window-size=1000,900 --screenshot='" + png + "' '" + url +
                         "' > /dev/null 2>&1")
                            .c_str()),
            0);
  const PngImage shot = decode_png(test::read_text(png), png, PngLayout::kRgb8, 4096);
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i + 2 < shot.bytes.size(); i += 3) {
    colours.insert(static_cast<std::uint32_t>(shot.bytes[i]) << 16 | shot.bytes[i + 1] << 8 |
                   shot.bytes[i + 2]);
  }
  out.colours = colours.size();
  return out;
}

/// Nothing fetched from anywhere: no src attribute, no href but to a picture held inline, no
/// URL but the SVG namespace.
void expect_self_contained(const std::string& html) {
  EXPECT_EQ(count(html, " src="), 0u);
  EXPECT_EQ(count(html, " href="), count(html, " href=\"data:image/png;base64,"));
  EXPECT_EQ(count(html, "://"), count(html, "http://www.w3.org/2000/svg"));
}

TEST(CliReport, ABatchsPageHoldsThePapersPlotsAndASortableTable) {
  test::TempDir dir;
  ASSERT_EQ(run_command(
                "scan --synthetic strawberry --count 4 --heights 0.25,0.35 --rolls 0:60:30 --out " +
                dir.path().string())
                .exit_code,
            0);
  const auto results = dir / "results.csv";
  ASSERT_EQ(run_command("batch " + (dir / "manifest.csv").string() + " --out " + results.string())
                .exit_code,
            0);
  const auto html = dir / "report.html";
  const auto r = run_command("report " + results.string() + " --out " + html.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string page = test::read_text(html);
  expect_self_contained(page);
  // Estimated against true volume, predicted against true mass, mass against volume: three
  // scatters; error by height, by roll and PCW: three bar charts; 24 samples in the table.
  EXPECT_EQ(count(page, "<svg class=\"plot scatter\""), 3u);
  EXPECT_EQ(count(page, "<svg class=\"plot bars\""), 3u);
  EXPECT_EQ(count(page, "<tr data-fields="), 24u);
  const Rendered shown = render(html, dir);
  EXPECT_NE(shown.dom.find("<table class=\"sortable\" id=\"samples\""), std::string::npos);
  EXPECT_EQ(count(shown.dom, "<svg class=\"plot"), 6u);
  // A blank or failed page is one or two colours; plots in a palette are hundreds.
  EXPECT_GT(shown.colours, 50u);

  // The page's behaviours, driven in a copy by a script added after the page's own: a click
  // on the error column's head sorts the rows by it (ascending first), a click on a row shows
  // its fields. The script leaves what it saw in an attribute the dumped DOM carries.
  std::string driven = page;
  driven.insert(driven.rfind("</body>"), R"(<script>
const table = document.getElementById('samples');
const column = Array.from(table.tHead.rows[0].cells).findIndex(h => h.textContent === 'error_%');
table.tHead.rows[0].cells[column].click();
const values = Array.from(table.tBodies[0].rows).map(r => parseFloat(r.cells[column].textContent));
const sorted = values.every((v, k) => k === 0 || values[k - 1] <= v);
table.tBodies[0].rows[0].click();
const detail = document.getElementById('detail');
document.body.setAttribute('data-check', 'sorted=' + sorted + ' shown=' + detail.style.display +
  ' fields=' + detail.querySelectorAll('tr').length);
</script>)");
  std::ofstream(dir / "driven.html") << driven;
  const std::string dom = render(dir / "driven.html", dir).dom;
  const auto at = dom.find("data-check=\"");
  ASSERT_NE(at, std::string::npos);
  const std::string check = dom.substr(at + 12, dom.find('"', at + 12) - at - 12);
  // Every column of the batch table is a field of the row shown.
  EXPECT_EQ(check,
            "sorted=true shown=block fields=" + std::to_string(read_csv(results).header.size()));
}

TEST(CliReport, CompareAndRegisterPagesAndBadInput) {
  test::TempDir dir;
  const std::string pear = (test::source_dir() / "meshes" / "pear.ply").string();
  ASSERT_EQ(run_command("scan " + pear + " --pile 4 --scenes 1 --heights 0.45 --seed 3 --out " +
                        dir.path().string())
                .exit_code,
            0);
  const auto reg = run_command("register --template " + pear + " --scene " +
                               (dir / "clouds" / "pile01_h0.45_r000.ply").string() + " --json");
  ASSERT_EQ(reg.exit_code, 0) << reg.err;
  std::ofstream(dir / "register.json") << reg.out;
  ASSERT_EQ(run_command("report " + (dir / "register.json").string() + " --out " +
                        (dir / "reg.html").string())
                .exit_code,
            0);
  const std::string reg_page = test::read_text(dir / "reg.html");
  expect_self_contained(reg_page);
  EXPECT_EQ(count(reg_page, "<tr data-fields="), 4u);
  EXPECT_EQ(count(reg_page, "class=\"segment\""), 4u);  // each pose's long axis
  EXPECT_GT(render(dir / "reg.html", dir).colours, 20u);

  // compare --meshes writes each strategy's mesh; the report draws each in its row, the meshes
  // found beside the JSON when the page is made from another directory.
  const auto cmp = run_command(
      "compare " + (test::source_dir() / "tests/data/scans/strawberry_0.35m.ply").string() +
      " --methods mirror-hull,hull --meshes " + (dir / "meshes").string() + " --json");
  ASSERT_EQ(cmp.exit_code, 0) << cmp.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "meshes" / "mirror-hull.ply"));
  EXPECT_TRUE(std::filesystem::exists(dir / "meshes" / "hull.ply"));
  std::ofstream(dir / "compare.json") << cmp.out;
  ASSERT_EQ(run_command("report " + (dir / "compare.json").string() + " --out " +
                        (dir / "cmp.html").string())
                .exit_code,
            0);
  const std::string cmp_page = test::read_text(dir / "cmp.html");
  expect_self_contained(cmp_page);
  EXPECT_EQ(count(cmp_page, "<tr data-fields="), 2u);
  EXPECT_EQ(count(cmp_page, "class=\"bar\""), 2u);
  EXPECT_EQ(count(cmp_page, "<svg class=\"render\""), 2u);
  const Rendered cmp_shown = render(dir / "cmp.html", dir);
  EXPECT_EQ(count(cmp_shown.dom, "<image "), 2u);
  EXPECT_GT(cmp_shown.colours, 20u);
  // A mesh gone since: its row says so, and the page is still made.
  std::filesystem::remove(dir / "meshes" / "hull.ply");
  ASSERT_EQ(run_command("report " + (dir / "compare.json").string() + " --out " +
                        (dir / "cmp2.html").string())
                .exit_code,
            0);
  const std::string cmp2 = test::read_text(dir / "cmp2.html");
  EXPECT_EQ(count(cmp2, "<svg class=\"render\""), 1u);
  EXPECT_NE(cmp2.find("hull.ply"), std::string::npos);
  // --meshes on a file is refused before any work.
  const auto on_file = run_command(
      "compare " + (test::source_dir() / "tests/data/scans/strawberry_0.35m.ply").string() +
      " --methods hull --meshes " + (dir / "compare.json").string());
  EXPECT_EQ(on_file.exit_code, 2) << on_file.err;
  EXPECT_NE(on_file.err.find("not a directory"), std::string::npos) << on_file.err;

  for (const std::string& bad : {(dir / "manifest.csv").string(), (dir / "poses.json").string()}) {
    const auto r = run_command("report " + bad + " --out " + (dir / "bad.html").string());
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_EQ(r.err.rfind("fruitmesh: error: ", 0), 0u) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.html"));
}

}  // namespace
}  // namespace fruitmesh
