#include "fruitmesh/core/voxel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "fruitmesh/core/cell_key.hpp"
#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

// Cell key -> dense slot, open addressing with linear probing in a power-of-two table at most
// half full: a few nanoseconds a lookup where std::unordered_map allocates a node per cell.
class SlotTable {
 public:
  explicit SlotTable(std::size_t expected) {
    std::size_t capacity = 16;
    int bits = 4;
    while (capacity < 2 * expected) {
      capacity *= 2;
      ++bits;
    }
    keys_.resize(capacity);
    slots_.assign(capacity, kEmpty);
    mask_ = capacity - 1;
    shift_ = 64 - bits;
  }

  // The slot of `key`, given the value `next` when the key is new; `inserted` says which.
  std::size_t find_or_insert(std::uint64_t key, std::size_t next, bool& inserted) {
    // Fibonacci hashing: the top bits of key times 2^64 / phi depend on every bit of the key,
    // so cells that differ along any axis (x in the low bits, z in the high) spread out.
    std::size_t at = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift_);
    while (slots_[at] != kEmpty) {
      if (keys_[at] == key) {
        inserted = false;
        return slots_[at];
      }
      at = (at + 1) & mask_;
    }
    keys_[at] = key;
    slots_[at] = next;
    inserted = true;
    return next;
  }

 private:
  static constexpr std::size_t kEmpty = std::numeric_limits<std::size_t>::max();
  std::vector<std::uint64_t> keys_;
  std::vector<std::size_t> slots_;
  std::size_t mask_ = 0;
  int shift_ = 60;
};

}  // namespace

std::vector<std::size_t> voxel_thin(const std::vector<Vec3>& points, double cell_m,
                                    VoxelPick pick) {
  if (!(cell_m > 0.0) || !std::isfinite(cell_m)) {
    throw Error("voxel thinning: the cell size must be finite and positive");
  }
  // Pass 1: each point's cell slot, and per cell the sum of its points (for kCentral) or the
  // mean of all points (for kOutermost).
  SlotTable slot_of(points.size());
  std::vector<std::size_t> slot(points.size());
  std::vector<Vec3> sum;
  std::vector<std::size_t> count;
  Vec3 mean = Vec3::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw Error("voxel thinning: point " + std::to_string(i) + " has a non-finite coordinate");
    }
    bool inserted = false;
    const std::size_t s =
        slot_of.find_or_insert(origin_cell_key(points[i], cell_m), sum.size(), inserted);
    if (inserted) {
      sum.push_back(Vec3::Zero());
      count.push_back(0);
    }
    slot[i] = s;
    sum[s] += points[i];
    ++count[s];
    mean += points[i];
  }
  if (!points.empty()) mean /= static_cast<double>(points.size());

  // Each cell's mean, once per cell (the same quotient as per point).
  if (pick == VoxelPick::kCentral) {
    for (std::size_t s = 0; s < sum.size(); ++s) sum[s] /= static_cast<double>(count[s]);
  }
  // Pass 2: per cell, the best point by the chosen rule (first wins ties: deterministic).
  constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> best(sum.size(), kNone);
  std::vector<double> best_score(sum.size(), 0.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::size_t s = slot[i];
    const double score = pick == VoxelPick::kCentral ? -(points[i] - sum[s]).squaredNorm()
                                                     : (points[i] - mean).squaredNorm();
    if (best[s] == kNone || score > best_score[s]) {
      best[s] = i;
      best_score[s] = score;
    }
  }
  // Increasing order without a sort: mark the chosen, then read them out in index order.
  std::vector<bool> chosen(points.size(), false);
  for (const std::size_t i : best) chosen[i] = true;
  std::vector<std::size_t> kept;
  kept.reserve(best.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (chosen[i]) kept.push_back(i);
  }
  return kept;
}

}  // namespace fruitmesh
