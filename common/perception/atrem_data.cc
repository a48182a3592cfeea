#include "common/perception/atrem_data.h"

#include <algorithm>
#include <cmath>

#include "common/env/geometry.h"
#include "common/env/rng.h"
#include "common/env/uav_env.h"
#include "common/util/check.h"

namespace dtd3::perception {
namespace {

void Push2(std::vector<float>* v, env::Vec2 p) {
  v->push_back(static_cast<float>(p.x));
  v->push_back(static_cast<float>(p.y));
}

const env::Threat* FindThreat(const std::vector<env::Threat>& truth, int track_id) {
  for (const env::Threat& t : truth) {
    if (t.track_id == track_id) return &t;
  }
  return nullptr;
}

}  // namespace

void AtremDataset::Clear() {
  inputs.clear();
  target_m.clear();
  anchor_m.clear();
  cv_m.clear();
  kf_m.clear();
  manoeuvre_m.clear();
  intent.clear();
  storm.clear();
  full_history.clear();
}

void AtremDataset::AppendFrom(const AtremDataset& other, int i) {
  DTD3_CHECK(other.input_floats == input_floats) << "input_floats " << other.input_floats << " vs " << input_floats;
  DTD3_CHECK(i >= 0 && i < other.size()) << "sample " << i << " of " << other.size();
  const auto row = other.inputs.begin() + static_cast<ptrdiff_t>(i) * input_floats;
  inputs.insert(inputs.end(), row, row + input_floats);
  auto copy2 = [i](const std::vector<float>& from, std::vector<float>* to) {
    to->push_back(from[2 * i]);
    to->push_back(from[2 * i + 1]);
  };
  copy2(other.target_m, &target_m);
  copy2(other.anchor_m, &anchor_m);
  copy2(other.cv_m, &cv_m);
  copy2(other.kf_m, &kf_m);
  manoeuvre_m.push_back(other.manoeuvre_m[i]);
  intent.push_back(other.intent[i]);
  storm.push_back(other.storm[i]);
  full_history.push_back(other.full_history[i]);
}

AtremLabeler::AtremLabeler(const AtremShape& shape, const PagKfParams& filter)
    : shape_(shape), bank_(filter), pending_(shape.horizon_steps + 1) {
  shape_.Check();
  histories_.reserve(kTracks);
  for (int i = 0; i < kTracks; ++i) histories_.emplace_back(shape.history_steps);
  for (auto& row : pending_) {
    for (Pending& p : row) p.input.resize(shape.input_floats());
  }
  Reset();
}

void AtremLabeler::Reset() {
  bank_.Reset();
  for (AtremHistory& h : histories_) h.Reset();
  for (auto& row : pending_) {
    for (Pending& p : row) p.valid = false;
  }
  step_ = 0;
}

void AtremLabeler::Step(const env::SensorFrame& frame, const std::vector<env::Threat>& truth, AtremDataset* out) {
  DTD3_CHECK(out->input_floats == shape_.input_floats())
      << "dataset input_floats " << out->input_floats << ", labeler " << shape_.input_floats();
  bank_.Step(frame.tracks);
  const int h = shape_.horizon_steps;
  const int rows = h + 1;

  // Labels for the samples recorded h steps ago, from the truth of now.
  if (step_ >= h) {
    for (Pending& p : pending_[(step_ - h) % rows]) {
      if (!p.valid) continue;
      p.valid = false;
      const env::Threat* t = FindThreat(truth, p.track_id);
      if (t == nullptr) continue;  // the track left the episode
      out->inputs.insert(out->inputs.end(), p.input.begin(), p.input.end());
      Push2(&out->target_m, t->pos - p.anchor);
      Push2(&out->anchor_m, p.anchor);
      Push2(&out->cv_m, p.cv);
      Push2(&out->kf_m, p.kf);
      out->manoeuvre_m.push_back(static_cast<float>(env::Norm(t->pos - (p.true_pos + shape_.horizon_s() * p.true_vel))));
      out->intent.push_back(p.intent);
      out->storm.push_back(p.storm);
      out->full_history.push_back(p.full_history);
    }
  }

  // Record this step's inputs; their labels come h steps later.
  auto& row = pending_[step_ % rows];
  for (Pending& p : row) p.valid = false;
  for (int slot = 0; slot < bank_.size(); ++slot) {
    const env::Threat* t = FindThreat(truth, bank_.track_id(slot));
    if (t == nullptr) continue;
    const PagKalmanFilter& f = bank_.filter(slot);
    AtremHistory& history = histories_[slot];
    history.Push(TrackKinematics::FromFilter(f));
    Pending& p = row[slot];
    p.valid = true;
    p.track_id = bank_.track_id(slot);
    history.Encode(p.input.data());
    p.anchor = f.position();
    p.cv = shape_.horizon_s() * f.velocity();
    p.kf = f.PredictAhead(h).position() - f.position();
    p.true_pos = t->pos;
    p.true_vel = t->vel;
    p.intent = static_cast<uint8_t>(t->intent);
    p.storm = frame.storm ? 1 : 0;
    p.full_history = history.size() == shape_.history_steps ? 1 : 0;
  }
  ++step_;
}

AtremDataset GenerateAtremDataset(const config::Config& config, const AtremDataOptions& options) {
  const AtremShape shape = AtremShape::FromConfig(config.perception(), config.env());
  AtremLabeler labeler(shape, PagKfParams::FromConfig(config.perception().filter(), config.env()));
  AtremDataset out;
  out.input_floats = shape.input_floats();
  env::UavEnv env(config.env());
  std::vector<float> obs(env::kMaxObsDim);
  for (int e = 0; e < options.episodes; ++e) {
    const uint64_t seed = options.first_seed + static_cast<uint64_t>(e);
    env::Rng rng(env::Mix64(seed ^ 0xa73e3d5ULL));
    const double amplitude = rng.Uniform(0.2, 0.9);  // rad of weave around the goal bearing
    const double rate = rng.Uniform(0.08, 0.25);     // rad per step of the weave's phase
    const double phase = rng.Uniform(0.0, 6.283185307179586);
    env.Reset(seed, obs.data());
    labeler.Reset();
    labeler.Step(env.sensor(), env.threats(), &out);
    while (!env.done()) {
      const env::UavState& u = env.uav();
      const env::Vec2 to_goal = env.goal() - u.pos;
      const double weave = amplitude * std::sin(phase + rate * env.step_count());
      const double err = env::WrapAngle(std::atan2(to_goal.y, to_goal.x) + weave - u.heading_rad);
      const float action[2] = {1.0f, static_cast<float>(std::clamp(2.0 * err, -1.0, 1.0))};
      env.Step(action, obs.data());
      labeler.Step(env.sensor(), env.threats(), &out);
    }
  }
  return out;
}

}  // namespace dtd3::perception
