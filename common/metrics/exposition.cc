#include "common/metrics/exposition.h"

#include <cmath>
#include <cstdio>

#include "common/util/check.h"

namespace dtd3::metrics {
namespace {

bool IsNameChar(char c, bool first, bool colon) {
  const bool alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || (colon && c == ':');
  return alpha || (!first && c >= '0' && c <= '9');
}

bool IsValidName(std::string_view name, bool colon) {
  if (name.empty()) return false;
  for (size_t i = 0; i < name.size(); ++i) {
    if (!IsNameChar(name[i], i == 0, colon)) return false;
  }
  return true;
}

std::string RenderLabels(const Labels& labels) {
  std::string out;
  for (const auto& [name, value] : labels) {
    DTD3_CHECK(IsValidLabelName(name)) << "label name '" << name << "'";
    if (!out.empty()) out += ',';
    out += name + "=\"" + EscapeLabelValue(value) + "\"";
  }
  return out;
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

bool IsValidMetricName(std::string_view name) { return IsValidName(name, true); }
bool IsValidLabelName(std::string_view name) { return IsValidName(name, false); }

std::string EscapeLabelValue(std::string_view value) {
  std::string out;
  out.reserve(value.size());
  for (char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string EscapeHelp(std::string_view help) {
  std::string out;
  out.reserve(help.size());
  for (char c : help) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string FormatValue(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "+Inf" : "-Inf";
  char buf[32];
  if (value == std::floor(value) && std::fabs(value) <= 9007199254740992.0) {
    std::snprintf(buf, sizeof buf, "%.0f", value);
  } else {
    std::snprintf(buf, sizeof buf, "%.17g", value);
  }
  return buf;
}

void Registry::SetCommonLabels(const Labels& labels) {
  const std::string rendered = RenderLabels(labels);
  util::MutexLock lock(mu_);
  common_labels_ = rendered;
}

void Registry::Set(const std::string& name, MetricType type, const std::string& help, double value,
                   const Labels& labels) {
  DTD3_CHECK(IsValidMetricName(name)) << "metric name '" << name << "'";
  DTD3_CHECK(type != MetricType::kCounter || EndsWith(name, "_total")) << "counter '" << name << "' needs _total";
  const std::string key = RenderLabels(labels);
  util::MutexLock lock(mu_);
  auto [it, inserted] = families_.try_emplace(name, Family{type, help, {}});
  DTD3_CHECK(inserted || (it->second.type == type && it->second.help == help))
      << "metric '" << name << "' redeclared with another type or help";
  it->second.series[key] = value;
}

std::string Registry::Render() const {
  util::MutexLock lock(mu_);
  std::string out;
  for (const auto& [name, family] : families_) {
    out += "# HELP " + name + " " + EscapeHelp(family.help) + "\n";
    out += "# TYPE " + name + (family.type == MetricType::kCounter ? " counter\n" : " gauge\n");
    for (const auto& [labels, value] : family.series) {
      std::string all = common_labels_;
      if (!all.empty() && !labels.empty()) all += ',';
      all += labels;
      out += name;
      if (!all.empty()) out += "{" + all + "}";
      out += " " + FormatValue(value) + "\n";
    }
  }
  return out;
}

}  // namespace dtd3::metrics
