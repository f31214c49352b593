#pragma once
/// \file
/// Resting poses of a rigid body on a level plane. With the body's surface points p_i and its
/// centroid c (body frame), resting on the plane below it along the unit direction d puts the
/// centroid at the height h(d) = max_i (p_i - c) . d above the plane (the support function
/// about c). A body left on the plane rolls until h stops falling, so its rests are the local
/// minima of h on the sphere of directions: the lowest-energy poses gravity allows.

#include <vector>

#include "fruitmesh/core/types.hpp"

namespace fruitmesh {

/// h(d): the centroid's height above the plane the body rests on along `down` (unit).
double rest_height(const std::vector<Vec3>& surface, const Vec3& centroid, const Vec3& down);

/// The rest the body reaches rolling from `down`: steepest descent of h on the sphere, each
/// step along minus the tangential part of (p* - c) for p* the support point (h's gradient),
/// its length doubled while h falls and halved when it rises, until it is below
/// `tolerance_rad`. Returns the unit down direction of the rest. Throws Error for an empty
/// surface or a zero `down`.
Vec3 roll_to_rest(const std::vector<Vec3>& surface, const Vec3& centroid, Vec3 down,
                  double tolerance_rad = 1e-5);

/// Every rest of the body: descents from `starts` directions spread evenly over the sphere
/// (a Fibonacci lattice), rests closer than `merge_rad` merged into the lowest, lowest first.
std::vector<Vec3> rest_directions(const std::vector<Vec3>& surface, const Vec3& centroid,
                                  int starts = 200, double merge_rad = 0.1);

}  // namespace fruitmesh
