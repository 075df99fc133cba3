// planner/assignment.h: optimal assignment (the Hungarian method), for re-slotting a formation.
//
// Given an r x c cost matrix with r <= c, finds the injective map row -> column that minimises
// the total cost, exactly, in O(r^2 c) (the shortest-augmenting-path form of Kuhn-Munkres with
// potentials, as in Jonker and Volgenant). The result depends only on the matrix (among equal-cost
// assignments, always the same one). Costs must be finite.
#pragma once

#include <vector>

namespace uavsim {

// cost[i][j]: the cost of giving row i column j. Every row has the same length, >= rows.
// Returns col[i] for every row i.
std::vector<int> min_cost_assignment(const std::vector<std::vector<double>>& cost);

}  // namespace uavsim
