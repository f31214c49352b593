// Faults from outside the process: a run killed at any moment leaves the output it was writing
// either as it was or complete, and a batch over corrupt files finishes every good one.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "fruitmesh/core/dataset.hpp"
#include "test_support.hpp"

extern char** environ;

namespace fruitmesh {
namespace {

using test::read_text;
using test::run_command;

/// The CLI started with `args`, its output streams discarded; its pid.
pid_t spawn_cli(const std::vector<std::string>& args) {
  std::vector<std::string> argv_storage = {FRUITMESH_CLI};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int failed = posix_spawn(&pid, FRUITMESH_CLI, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  EXPECT_EQ(failed, 0);
  return pid;
}

/// Seconds one uninterrupted run of `args` takes; it must succeed.
double timed_run(const std::vector<std::string>& args) {
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = spawn_cli(args);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// A batch's table without its `ms` column, the one field two runs may differ in.
CsvTable without_timings(CsvTable t) {
  const int ms = t.column("ms");
  if (ms < 0) return t;
  t.header.erase(t.header.begin() + ms);
  for (auto& row : t.rows) row.erase(row.begin() + ms);
  return t;
}

/// Waits until `out` no longer holds `old_size` bytes, as a write in place would show the moment
/// it truncates the file, or until `limit` has passed.
void wait_for_a_change(const std::filesystem::path& out, std::uintmax_t old_size,
                       std::chrono::duration<double> limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  std::error_code ignored;
  while (std::chrono::steady_clock::now() < end &&
         std::filesystem::file_size(out, ignored) == old_size) {
  }
}

/// Kills `args` with SIGKILL kTrials times and checks that `out` then holds the bytes it held
/// before the run or the complete output, which `same_as_complete` compares against the
/// uninterrupted run's. Half the kills come at random moments over 0.2 to 1.1 times the run
/// time; the other half the moment the file at `out` changes size, the moment a write in place
/// would leave it partial.
template <typename Same>
void kill_at_random_moments(const std::vector<std::string>& args, const std::filesystem::path& out,
                            Same same_as_complete) {
  constexpr int kTrials = 12;
  const std::string old_bytes = "the file as it was before the run\n";
  test::write_text(out, old_bytes);
  const double seconds = timed_run(args);
  ASSERT_NE(read_text(out), old_bytes);
  const std::string complete = read_text(out);
  std::mt19937 random(17);
  std::uniform_real_distribution<double> moment(0.2 * seconds, 1.1 * seconds);
  int killed_before_the_end = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    test::write_text(out, old_bytes);
    const pid_t pid = spawn_cli(args);
    if (trial % 2 == 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(moment(random)));
    } else {
      wait_for_a_change(out, old_bytes.size(), std::chrono::duration<double>(2 * seconds));
    }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    killed_before_the_end += WIFSIGNALED(status);
    const std::string now = read_text(out);
    EXPECT_TRUE(now == old_bytes || same_as_complete(now, complete))
        << args[0] << ": a partial file after kill " << trial << " (" << now.size() << " of "
        << complete.size() << " bytes)";
  }
  // Some kills landed while the command ran, or the test proved nothing.
  EXPECT_GT(killed_before_the_end, 0) << args[0];
}

TEST(CliFaults, AKilledRunLeavesTheOldFileOrTheNewOne) {
  test::TempDir dir;
  const auto exact = [](const std::string& a, const std::string& b) { return a == b; };

  const std::filesystem::path mesh = dir / "mesh.ply";
  kill_at_random_moments(
      {"reconstruct", (test::source_dir() / "tests/data/scans/strawberry_0.35m.ply").string(),
       "--method", "poisson", "--out", mesh.string()},
      mesh, exact);

  const std::filesystem::path repaired = dir / "repaired.ply";
  kill_at_random_moments(
      {"audit", test::ycb_mesh("013_apple").string(), "--repair", repaired.string()}, repaired,
      exact);

  ASSERT_EQ(run_command("scan --synthetic strawberry --count 3 --heights 0.35 --rolls 0:90:15 "
                        "--out " +
                        (dir / "set").string())
                .exit_code,
            0);
  const std::filesystem::path table = dir / "results.csv";
  const std::filesystem::path parsed = dir / "parsed.csv";
  kill_at_random_moments(
      {"batch", (dir / "set" / "manifest.csv").string(), "--jobs", "2", "--out", table.string()},
      table, [&](const std::string& now, const std::string& complete) {
        test::write_text(parsed, now);
        const CsvTable a = without_timings(read_csv(parsed));
        test::write_text(parsed, complete);
        const CsvTable b = without_timings(read_csv(parsed));
        return a.header == b.header && a.rows == b.rows;
      });
}

TEST(CliFaults, ABatchWithCorruptFilesMeasuresEveryGoodOne) {
  // 2,000 views, every 20th of them corrupt (5%): truncated mid-vertex, a header that lies
  // about its vertex count, an empty file, NaN coordinates, or missing. Every good view gets its
  // row; every bad one exactly one error row naming its fault; the batch exits 0.
  test::TempDir dir;
  constexpr int kViews = 2000, kEveryBad = 20;
  const std::string cloud =
      read_text((test::source_dir() / "tests/data/scans/strawberry_0.35m.ply").string());
  const std::size_t header_end = cloud.find("end_header\n") + 11;
  std::string manifest = "file,mass_g,volume_cm3,fruit_id\n";
  int bad = 0;
  for (int i = 0; i < kViews; ++i) {
    const std::string name = "view" + std::to_string(i) + ".ply";
    const std::filesystem::path path = dir / name;
    if (i % kEveryBad != kEveryBad - 1) {
      if (i == 0) {
        test::write_text(path, cloud);
      } else {
        std::filesystem::create_hard_link(dir / "view0.ply", path);
      }
    } else {
      ++bad;
      switch ((i / kEveryBad) % 5) {
        case 0:  // truncated in the middle of the vertex data
          test::write_text(path, cloud.substr(0, header_end + (cloud.size() - header_end) / 2));
          break;
        case 1: {  // the header claims a hundred times the vertices the file holds
          std::string lying = cloud;
          const std::size_t at = lying.find("element vertex ") + 15;
          lying.insert(at, "99");
          test::write_text(path, lying);
          break;
        }
        case 2:
          test::write_text(path, "");
          break;
        case 3:
          test::write_text(path,
                           "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                           "property float y\nproperty float z\nend_header\nnan 0 0\n0 0 1\n");
          break;
        default:  // named in the manifest, not on disk
          break;
      }
    }
    manifest += name + ",10,10.5,fruit" + std::to_string(i % 7) + "\n";
  }
  test::write_text(dir / "manifest.csv", manifest);
  const std::filesystem::path out = dir / "results.csv";
  const auto r =
      run_command("batch " + (dir / "manifest.csv").string() + " --jobs 2 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CsvTable table = read_csv(out);
  ASSERT_EQ(table.rows.size(), static_cast<std::size_t>(kViews));
  const int status = table.column("status"), file = table.column("file");
  const int error = table.column("error");
  ASSERT_GE(status, 0);
  ASSERT_GE(error, 0);
  int ok = 0, errors = 0;
  for (const auto& row : table.rows) {
    const int index = std::stoi(row[file].substr(4));
    const bool expected_bad = index % kEveryBad == kEveryBad - 1;
    EXPECT_EQ(row[status], expected_bad ? "error" : "ok") << row[file] << ": " << row[error];
    if (expected_bad) {
      EXPECT_FALSE(row[error].empty()) << row[file];
    }
    ok += row[status] == "ok";
    errors += row[status] == "error";
  }
  EXPECT_EQ(ok, kViews - bad);
  EXPECT_EQ(errors, bad);
}

TEST(CliFaults, TenMillionPointsRunUnderAGibibyte) {
  // A table of 9.9 million points with a 20 mm sphere's visible cap of 100,000 on it, as binary
  // float PLY (120 MB), through `estimate` with its address space capped at 1 GiB (prlimit):
  // docs/testing.md has the measured peak. The cap is the claim: the run must fit under it.
  constexpr std::size_t kPoints = 10'000'000, kFruit = kPoints / 100;
  constexpr double kTableZ = 0.5, kRadius = 0.02, kSigma = 0.0005;
  test::TempDir dir;
  const std::filesystem::path cloud = dir / "cloud.ply";
  std::string bytes = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                      std::to_string(kPoints) +
                      "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  const std::size_t header = bytes.size();
  bytes.resize(header + kPoints * 3 * sizeof(float));
  std::mt19937 random(1);
  std::uniform_real_distribution<float> across(-0.5f, 0.5f);
  std::normal_distribution<float> noise(0.0f, static_cast<float>(kSigma)), unit(0.0f, 1.0f);
  char* at = bytes.data() + header;
  const auto put = [&](float x, float y, float z) {
    const float xyz[3] = {x, y, z};
    std::memcpy(at, xyz, sizeof(xyz));  // x86 and ARM Linux: little endian, as declared
    at += sizeof(xyz);
  };
  for (std::size_t i = 0; i < kPoints - kFruit;) {
    const float x = across(random), y = across(random);
    if (x * x + y * y < kRadius * kRadius) continue;  // hidden under the fruit
    put(x, y, static_cast<float>(kTableZ) + noise(random));
    ++i;
  }
  for (std::size_t i = 0; i < kFruit; ++i) {
    Vec3 d(unit(random), unit(random), unit(random));
    d.normalize();
    d.z() = -std::abs(d.z());  // the half facing the camera at the origin
    const Vec3 p = Vec3(0, 0, kTableZ - kRadius) + kRadius * d;
    put(static_cast<float>(p.x()), static_cast<float>(p.y()),
        static_cast<float>(p.z()) + noise(random));
  }
  test::write_text(cloud, bytes);
  bytes = std::string();
  const std::string command = "prlimit --as=1073741824 '" + std::string(FRUITMESH_CLI) +
                              "' estimate '" + cloud.string() + "' --json > '" +
                              (dir / "out.json").string() + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << read_text(dir / "out.json");
  const std::string out = read_text(dir / "out.json");
  EXPECT_NE(out.find("\"input\": 10000000"), std::string::npos) << out;
}

}  // namespace
}  // namespace fruitmesh
