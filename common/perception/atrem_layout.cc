#include "common/perception/atrem_layout.h"

#include <string>
#include <utility>
#include <vector>

#include "common/util/fnv1a.h"

namespace dtd3::perception {

std::vector<util::ParameterShape> AtremParameterShapes(const AtremShape& s) {
  s.Check();
  const int64_t d = s.embed_width, h = s.lstm_hidden, e = s.attention_width(), f = kAtremStepFeatures;
  std::vector<util::ParameterShape> params = {{"gate", {e}},  // registered on the root module, so listed first
                                              {"embed_fc1.weight", {d, f}},
                                              {"embed_fc1.bias", {d}},
                                              {"embed_norm.weight", {d}},
                                              {"embed_norm.bias", {d}},
                                              {"embed_fc2.weight", {d, d}},
                                              {"embed_fc2.bias", {d}}};
  for (const char* suffix : {"", "_reverse"}) {
    const std::string p = "lstm.";
    params.push_back({p + "weight_ih_l0" + suffix, {4 * h, d}});
    params.push_back({p + "weight_hh_l0" + suffix, {4 * h, h}});
    params.push_back({p + "bias_ih_l0" + suffix, {4 * h}});
    params.push_back({p + "bias_hh_l0" + suffix, {4 * h}});
  }
  const std::vector<util::ParameterShape> tail = {{"attn_in_proj.weight", {3 * e, e}}, {"attn_in_proj.bias", {3 * e}},
                                                  {"attn_out_proj.weight", {e, e}},    {"attn_out_proj.bias", {e}},
                                                  {"head_fc1.weight", {d, e}},         {"head_fc1.bias", {d}},
                                                  {"head_fc2.weight", {3, d}},         {"head_fc2.bias", {3}}};
  params.insert(params.end(), tail.begin(), tail.end());
  return params;
}

size_t AtremParameterCount(const AtremShape& s) {
  s.Check();
  const size_t d = s.embed_width, h = s.lstm_hidden, e = s.attention_width(), f = kAtremStepFeatures;
  const size_t embed = (d * f + d) + 2 * d + (d * d + d);
  const size_t lstm = 2 * (4 * h * d + 4 * h * h + 2 * 4 * h);
  const size_t attention = (3 * e * e + 3 * e) + (e * e + e);
  const size_t head = (d * e + d) + (3 * d + 3);
  return e /* gate */ + embed + lstm + attention + head;
}

std::vector<std::string> AtremParameterNames(const AtremShape& shape) {
  std::vector<std::string> names;
  for (util::ParameterShape& p : AtremParameterShapes(shape)) names.push_back(std::move(p.name));
  return names;
}

uint64_t AtremLayoutHash(const AtremShape& s) {
  std::string layout = "atrem:v1;T=" + std::to_string(s.history_steps) + ";d=" + std::to_string(s.embed_width) +
                       ";lstm=" + std::to_string(s.lstm_hidden) + ";heads=" + std::to_string(s.attention_heads) +
                       ";h=" + std::to_string(s.horizon_steps) + ";dt=" + std::to_string(s.dt_s) +
                       ";scales=" + std::to_string(kAtremPositionScaleM) + "," +
                       std::to_string(kAtremVelocityScaleMps) + "," + std::to_string(kAtremAccelScaleMps2) + "," +
                       std::to_string(kAtremDisplacementScaleM) + ";";
  util::AppendParameterShapes(AtremParameterShapes(s), &layout);
  return util::Fnv1a(layout);
}

}  // namespace dtd3::perception
