// planner/priority.h: who avoids whom (section 4.2).
//
// UAVs are numbered before planning; priority falls as the number rises, so index 0 (the lead
// plane) is highest. Under the paper's rule a UAV treats as moving obstacles only the teammates
// of HIGHER priority: in Figure 4, wingman 1 avoids only the leader and wingman 2 avoids the
// leader and wingman 1, which breaks the symmetric mutual avoidance that stalls both.
#pragma once

#include <string>
#include <vector>

namespace uavsim {

enum class Avoidance {
  kPriority,  // the paper's rule
  kMutual,    // everyone avoids everyone: reproduces Figure 4's stalemate
  kNone,      // no teammate avoidance (terrain and obstacles are still avoided): a baseline
};

const char* avoidance_name(Avoidance a);
// parses "priority", "mutual", "none"; false when `s` is none of them
bool parse_avoidance(const std::string& s, Avoidance* out);

// Priority ranks. rank[i] is UAV i's place in the order (0 = highest). By default rank[i] = i;
// a scene may give an explicit order. order[k] is the UAV of rank k: the planning order.
struct Priority {
  std::vector<int> rank;
  std::vector<int> order;

  static Priority by_index(int n);
  // from an explicit order (a permutation of 0..n-1; the caller validates)
  static Priority from_order(const std::vector<int>& order);
};

// does UAV i treat UAV j as an obstacle?
inline bool must_avoid(Avoidance mode, const Priority& p, int i, int j) {
  if (i == j) return false;
  switch (mode) {
    case Avoidance::kPriority:
      return p.rank[j] < p.rank[i];
    case Avoidance::kMutual:
      return true;
    case Avoidance::kNone:
      return false;
  }
  return false;
}

}  // namespace uavsim
