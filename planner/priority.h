// planner/priority.h: who avoids whom (section 4.2), and how.
//
// UAVs are numbered before planning; priority falls as the number rises, so index 0 (the lead
// plane) is highest. Under the paper's rule a formation member treats as moving obstacles only
// the members of HIGHER priority, seeing their paths as committed this tick (they decide first):
// in Figure 4, wingman 1 avoids only the leader and wingman 2 avoids the leader and wingman 1,
// which breaks the symmetric mutual avoidance that stalls both.
//
// The paper's rule is for a formation. A swarm of strangers (UAVs in no formation, or a member
// and a non-member) needs every pair kept apart, so under the default rule strangers avoid each
// other mutually: each plans against the other's last command held (Jacobi: what the other did
// last tick, not what it decides now), so neither depends on the other's decision this tick and
// a swarm's decisions are all independent.
//
// The rule leaves the whole burden on the junior, which can be left without a way out: boxed in
// by two seniors that close on it, or overtaken by a faster one (four of a thousand Figure 7
// variants collided so). A junior whose controller finds every command it weighs in contact
// says so (Decision::no_way_out), and for a prediction horizon after that its seniors avoid it
// too, through its last command held (priority escalation; PlanScratch::escalated_until_s).
// No shipped scene has such a junior: their trajectories are the paper's rule's alone.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace uavsim {

enum class Avoidance : std::uint8_t {
  kPriority,     // default: the paper's rule inside the formation; strangers mutually (Jacobi)
  kPriorityAll,  // the paper's rule for every pair, strangers included
  kMutual,       // everyone avoids everyone, against their last commands held (Figure 4)
  kNone,         // no teammate avoidance (terrain and obstacles are still avoided): a baseline
};

const char* avoidance_name(Avoidance a);
// parses "priority", "priority_all", "mutual", "none"; false when `s` is none of them
bool parse_avoidance(const std::string& s, Avoidance* out);
// "priority, priority_all, mutual, none", for messages
const char* avoidance_names();

// Priority ranks. rank[i] is UAV i's place in the order (0 = highest). By default rank[i] = i;
// a scene may give an explicit order. order[k] is the UAV of rank k: the planning order.
struct Priority {
  std::vector<int> rank;
  std::vector<int> order;

  static Priority by_index(int n);
  // from an explicit order (a permutation of 0..n-1; the caller validates)
  static Priority from_order(const std::vector<int>& order);
};

// how UAV i treats UAV j
enum class Relation : std::uint8_t {
  kIgnore,  // not an obstacle to i
  kSenior,  // an obstacle that decides before i: i avoids its committed path of this tick
  kMutual,  // an obstacle i avoids through its last command held (no order between the two)
};

// `member[k]`: UAV k belongs to the formation (the paper's rule applies between members)
inline Relation relation(Avoidance mode, const Priority& p, const std::vector<std::uint8_t>& member,
                         int i, int j) {
  if (i == j) return Relation::kIgnore;
  switch (mode) {
    case Avoidance::kPriority:
      if (member[static_cast<std::size_t>(i)] && member[static_cast<std::size_t>(j)])
        return p.rank[static_cast<std::size_t>(j)] < p.rank[static_cast<std::size_t>(i)]
                   ? Relation::kSenior
                   : Relation::kIgnore;
      return Relation::kMutual;
    case Avoidance::kPriorityAll:
      return p.rank[static_cast<std::size_t>(j)] < p.rank[static_cast<std::size_t>(i)]
                 ? Relation::kSenior
                 : Relation::kIgnore;
    case Avoidance::kMutual:
      return Relation::kMutual;
    case Avoidance::kNone:
      return Relation::kIgnore;
  }
  return Relation::kIgnore;
}

// does UAV i treat UAV j as an obstacle (under the paper's rule for every pair, or the others)?
inline bool must_avoid(Avoidance mode, const Priority& p, int i, int j) {
  const std::vector<std::uint8_t> all(p.rank.size(), 1);
  return relation(mode, p, all, i, j) != Relation::kIgnore;
}

}  // namespace uavsim
