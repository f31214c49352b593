#pragma once
/// \file
/// How the chain closes a fruit it saw from one side: a completion of the hidden side and a
/// surface strategy of fruitmesh/reconstruct/surface.hpp, and the one table of the names the
/// command line, the Python module and `compare` give them (docs/strategies.md compares them).

#include <span>
#include <string>

#include "fruitmesh/reconstruct/surface.hpp"

namespace fruitmesh {

/// What stands for the side of the fruit the camera did not see.
enum class Completion {
  kNone,         ///< nothing: the surface closes the observed points alone
  kMirror,       ///< the paper's mirror completion (Sec. IV-B, eq. 9)
  kRevolution,   ///< a solid of revolution fitted to the observed surface, resting on the
                 ///< table (fruitmesh/complete/revolution.hpp); a standing fruit or one with
                 ///< no table, or a solid that cannot rest, is closed by the mirror instead
  kShapeFactor,  ///< the height field pressed toward the table by kHeightfieldShapeFactor
};

/// A surface and a completion. Not every pair makes sense (a height field is closed by the
/// table, so nothing is mirrored under it): offered_strategies() lists those that do.
struct Strategy {
  SurfaceMethod surface = SurfaceMethod::kHeightfield;
  Completion completion = Completion::kShapeFactor;
  friend bool operator==(const Strategy&, const Strategy&) = default;
};

/// Volume of a fruit lying on a table over the volume of its height field (the visible
/// surface's columns down to the table). 0.80 for any spheroid lying with its axis level, 0.88
/// for a cylinder; fruit lie between. This is the least-squares value over the tune collection
/// of docs/results.md (scripts/shape_factor.py measures it), a property of fruit shapes, not
/// of a sensor.
inline constexpr double kHeightfieldShapeFactor = 0.856;
/// The tune collection's views see their fruit at most 20 degrees off the table normal; beyond
/// 25 (a margin past what was measured) heightfield-scaled hands over to mirror-hull, whose
/// mirror covers the side an oblique camera cannot see (docs/pipeline.md, section 6d).
inline constexpr double kHeightfieldMaxTiltDeg = 25.0;

struct NamedStrategy {
  const char* name;
  Strategy strategy;
};

/// Every strategy the chain offers with its name, in the order `compare` reports them:
/// "hull", "mirror-hull", "alpha", "mirror-alpha", "wrap", "mirror-wrap", "poisson",
/// "mirror-poisson", "afront", "mirror-afront", "heightfield", "revolution" and
/// "heightfield-scaled" (the default, Strategy{}).
std::span<const NamedStrategy> offered_strategies();
/// The offered strategy of that name; Error naming the offered ones otherwise.
Strategy strategy_from_name(const std::string& name);
/// The name of an offered strategy; Error for a pair offered_strategies() does not hold.
const char* strategy_name(const Strategy& strategy);
/// The offered names, comma-separated, in the table's order (for help texts and errors).
std::string offered_strategy_names();

}  // namespace fruitmesh
