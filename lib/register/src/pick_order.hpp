#pragma once
// The pick order of found fruit (internal to the register module; paper 001, Sec. 4).

#include <vector>

#include "fruitmesh/register/pile.hpp"

namespace fruitmesh::detail {

/// Numbers the objects for picking, reordering them: highest above the table first; heights
/// within tie_m of a layer's highest member are one layer, in which the most visible (least
/// occluded) comes first.
void assign_pick_order(std::vector<DetectedObject>& objects, double tie_m);

}  // namespace fruitmesh::detail
