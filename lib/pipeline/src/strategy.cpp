#include "fruitmesh/pipeline/strategy.hpp"

#include <algorithm>

#include "fruitmesh/core/error.hpp"

namespace fruitmesh {
namespace {

using enum SurfaceMethod;
using enum Completion;

constexpr NamedStrategy kStrategies[] = {
    {"hull", {kHull, kNone}},
    {"mirror-hull", {kHull, kMirror}},
    {"alpha", {kAlpha, kNone}},
    {"mirror-alpha", {kAlpha, kMirror}},
    {"wrap", {kWrap, kNone}},
    {"mirror-wrap", {kWrap, kMirror}},
    {"poisson", {kPoisson, kNone}},
    {"mirror-poisson", {kPoisson, kMirror}},
    {"afront", {kAfront, kNone}},
    {"mirror-afront", {kAfront, kMirror}},
    {"heightfield", {kHeightfield, kNone}},
    {"revolution", {kHull, kRevolution}},  // the hull closes its mirror fallback
    {"heightfield-scaled", {kHeightfield, kShapeFactor}},
};

}  // namespace

std::span<const NamedStrategy> offered_strategies() { return kStrategies; }

std::string offered_strategy_names() {
  std::string names;
  for (const NamedStrategy& entry : kStrategies) {
    names += (names.empty() ? "" : ", ") + std::string(entry.name);
  }
  return names;
}

Strategy strategy_from_name(const std::string& name) {
  const auto found = std::ranges::find_if(
      kStrategies, [&](const NamedStrategy& entry) { return name == entry.name; });
  if (found == std::end(kStrategies)) {
    throw Error("unknown method '" + name + "' (expected one of " + offered_strategy_names() + ")");
  }
  return found->strategy;
}

const char* strategy_name(const Strategy& strategy) {
  const auto found = std::ranges::find_if(
      kStrategies, [&](const NamedStrategy& entry) { return entry.strategy == strategy; });
  if (found == std::end(kStrategies)) {
    throw Error(std::string("no strategy closes the ") + surface_method_name(strategy.surface) +
                " surface with that completion (the offered ones: " + offered_strategy_names() +
                ")");
  }
  return found->name;
}

}  // namespace fruitmesh
