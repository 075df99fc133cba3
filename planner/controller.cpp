#include "planner/controller.h"

#include "models/demand.h"
#include "planner/apf_planner.h"
#include "planner/guidance.h"

namespace uavsim {

namespace {

template <class P>
std::string validate_as(std::span<const Field<P>> fields, std::span<const double> values) {
  return from_values<P>(fields, values).validate();
}

// the one table of built-in controllers: a new one is a row here (and its own source files)
std::vector<ControllerInfo>& table() {
  static std::vector<ControllerInfo> t = {
      {"apf",
       "the paper's artificial-potential-field planner: 27 trend candidates scored over "
       "model-predicted primitives (section 5.3)",
       specs_of(apf_fields()),
       [](std::span<const double> v) { return validate_as(apf_fields(), v); },
       [](std::span<const double> v) -> std::unique_ptr<Controller> {
         return std::make_unique<ApfPlanner>(from_values(apf_fields(), v));
       }},
      {"guidance",
       "geometric guidance law mapped to the nearest trend, reactive avoidance, no look-ahead "
       "(a baseline)",
       specs_of(guidance_fields()),
       [](std::span<const double> v) { return validate_as(guidance_fields(), v); },
       [](std::span<const double> v) -> std::unique_ptr<Controller> {
         return std::make_unique<GuidanceController>(from_values(guidance_fields(), v));
       }},
  };
  return t;
}

}  // namespace

std::span<const ControllerInfo> builtin_controllers() { return table(); }

const ControllerInfo* find_controller(const std::string& name) {
  for (const ControllerInfo& c : table())
    if (name == c.name) return &c;
  return nullptr;
}

std::string register_controller(const ControllerInfo& info) {
  if (!info.name || !*info.name) return "a controller needs a name";
  if (!info.make) return std::string("controller '") + info.name + "' has no make function";
  if (find_controller(info.name)) return std::string("controller '") + info.name + "' exists already";
  for (const ParamSpec& p : info.params)
    if (!p.key || !*p.key) return std::string("controller '") + info.name + "': a parameter has no key";
  table().push_back(info);
  return {};
}

std::string controller_names() {
  std::string s;
  for (const ControllerInfo& c : table()) {
    if (!s.empty()) s += ", ";
    s += c.name;
  }
  return s;
}

std::vector<double> ControllerSpec::resolved() const {
  const ControllerInfo* info = find_controller(type);
  UAVSIM_DEMAND(info != nullptr);
  if (!values.empty() || info->params.empty()) {
    UAVSIM_DEMAND(values.size() == info->params.size());
    return values;
  }
  std::vector<double> v;
  for (const ParamSpec& p : info->params) v.push_back(p.default_value);
  return v;
}

std::unique_ptr<Controller> ControllerSpec::make() const {
  const ControllerInfo* info = find_controller(type);
  UAVSIM_DEMAND(info != nullptr);
  return info->make(resolved());
}

}  // namespace uavsim
