#include "learner/agent.h"

#include <cstring>
#include <stdexcept>
#include <string>

#include "common/util/check.h"

namespace dtd3::learner {

void MetricList::Add(const char* name, double value) {
  DTD3_CHECK(size_ != kCapacity) << "MetricList: more than " + std::to_string(kCapacity) + " metrics (adding '" +
                                        std::string(name ? name : "(null)") + "')";
  items_[static_cast<size_t>(size_++)] = Metric{name, value};
}

const double* MetricList::Find(const char* name) const {
  for (const Metric& m : *this) {
    if (std::strcmp(m.name, name) == 0) return &m.value;
  }
  return nullptr;
}

}  // namespace dtd3::learner
