#include "planner/priority.h"

namespace uavsim {

const char* avoidance_name(Avoidance a) {
  switch (a) {
    case Avoidance::kPriority:
      return "priority";
    case Avoidance::kPriorityAll:
      return "priority_all";
    case Avoidance::kMutual:
      return "mutual";
    case Avoidance::kNone:
      return "none";
  }
  return "?";
}

bool parse_avoidance(const std::string& s, Avoidance* out) {
  if (s == "priority")
    *out = Avoidance::kPriority;
  else if (s == "priority_all")
    *out = Avoidance::kPriorityAll;
  else if (s == "mutual")
    *out = Avoidance::kMutual;
  else if (s == "none")
    *out = Avoidance::kNone;
  else
    return false;
  return true;
}

const char* avoidance_names() { return "priority, priority_all, mutual, none"; }

Priority Priority::by_index(int n) {
  Priority p;
  for (int i = 0; i < n; ++i) {
    p.rank.push_back(i);
    p.order.push_back(i);
  }
  return p;
}

Priority Priority::from_order(const std::vector<int>& order) {
  Priority p;
  p.order = order;
  p.rank.assign(order.size(), 0);
  for (std::size_t k = 0; k < order.size(); ++k) p.rank[order[k]] = static_cast<int>(k);
  return p;
}

}  // namespace uavsim
