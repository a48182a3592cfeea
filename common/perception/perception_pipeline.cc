#include "common/perception/perception_pipeline.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "common/env/body_frame.h"
#include "common/util/check.h"

namespace dtd3::perception {
namespace {

double DistanceSquared(env::Vec2 a, env::Vec2 b) {
  const env::Vec2 d = a - b;
  return d.x * d.x + d.y * d.y;
}

// The report of `track_id` in `frame`, or null.
const env::TrackReport* FindReport(const env::SensorFrame& frame, int track_id) {
  for (const env::TrackReport& r : frame.tracks) {
    if (r.track_id == track_id) return &r;
  }
  return nullptr;
}

}  // namespace

PerceptionPipeline::PerceptionPipeline(const config::Config& config, int expected_copies, TrackPredictor* predictor)
    : layout_(policy::PolicyStateLayoutFor(config)),
      filter_params_(PagKfParams::FromConfig(config.perception().filter(), config.env())),
      fusion_(FusionParams::FromConfig(config.perception().fusion())),
      predictor_(predictor),
      inv_arena_(1.0 / config.env().arena_size_m()),
      inv_vmax_(1.0 / config.env().v_max_mps()),
      inv_umax_(1.0 / config.env().u_max_mps2()),
      sentinel_(static_cast<float>(config.env().sentinel())),
      egocentric_(config.env().observation() == config::EnvConfig::EGOCENTRIC),
      uav_radius_m_(config.env().uav_radius_m()),
      threat_radius_m_(config.env().threat().radius_m()) {
  DTD3_CHECK(!(config.perception().atrem() && predictor_ == nullptr))
      << "perception.atrem (true) needs a track predictor: ATREM is not built yet; set perception.atrem: false";
  DTD3_CHECK(config.perception().atrem() || predictor_ == nullptr)
      << "a track predictor was given but perception.atrem is false";
  banks_.reserve(std::max(expected_copies, 1));
  started_.reserve(std::max(expected_copies, 1));
  in_call_.reserve(std::max(expected_copies, 1));
  for (int i = 0; i < expected_copies; ++i) EnsureCopy(i);
}

void PerceptionPipeline::EnsureCopy(int copy) {
  DTD3_CHECK(copy >= 0) << "copy id " << copy << " must be >= 0";
  while (static_cast<int>(banks_.size()) <= copy) {
    banks_.emplace_back(filter_params_);
    started_.push_back(0);
    in_call_.push_back(0);
    kept_.emplace_back();
    kept_valid_.emplace_back();
    kept_valid_.back().fill(0);
  }
}

const TrackBank& PerceptionPipeline::bank(int copy) const {
  DTD3_CHECK(copy >= 0 && copy < static_cast<int>(banks_.size()) && started_[copy]) << "copy " << copy << " not seen";
  return banks_[copy];
}

void PerceptionPipeline::OrderTracks(const TrackBank& bank, const env::SensorFrame& frame, RowScratch* row) const {
  // Nearest first by the position the state will show: the estimate when
  // filtered, else the report (the raw observation's order; a track without
  // a report this frame is not in the raw observation either). Insertion
  // sort, ties in slot order, as env::BuildObservation orders its slots.
  std::array<double, kSlots> key{};
  row->count = 0;
  for (int s = 0; s < bank.size(); ++s) {
    double d;
    if (layout_.filtered) {
      d = DistanceSquared(bank.filter(s).position(), frame.uav_pos);
    } else {
      const env::TrackReport* r = FindReport(frame, bank.track_id(s));
      if (r == nullptr) continue;
      d = DistanceSquared(r->pos, frame.uav_pos);
    }
    int j = row->count++;
    while (j > 0 && key[j - 1] > d) {
      key[j] = key[j - 1];
      row->slot[j] = row->slot[j - 1];
      --j;
    }
    key[j] = d;
    row->slot[j] = s;
  }
}

void PerceptionPipeline::WriteFiltered(const TrackBank& bank, const env::SensorFrame& frame, const RowScratch& row,
                                       float* state) const {
  for (int k = 0; k < kSlots; ++k) {
    float* slot = state + env::kObsDynamic + 2 * k;
    if (k < row.count) {
      const env::Vec2 r = bank.filter(row.slot[k]).position() - frame.uav_pos;
      slot[0] = static_cast<float>(r.x * inv_arena_);
      slot[1] = static_cast<float>(r.y * inv_arena_);
    } else {
      slot[0] = slot[1] = sentinel_;
    }
  }
  if (egocentric_) {
    // The body-frame threat slots from the same estimates, in the same
    // order: bearing and proximity of the filter's position, the filter's
    // velocity minus the UAV's; all 0 for an empty slot, as in the raw block.
    const env::BodyFrame body(frame.uav_heading_rad);
    for (int k = 0; k < kSlots; ++k) {
      float* ego = state + env::kObsEgoDynamic + env::kEgoDynamicStride * k;
      if (k < row.count) {
        const PagKalmanFilter& f = bank.filter(row.slot[k]);
        env::WriteEgoThreatSlot(body, f.position() - frame.uav_pos, f.velocity() - frame.uav_vel, threat_radius_m_,
                                uav_radius_m_, inv_vmax_, ego);
      } else {
        std::fill(ego, ego + env::kEgoDynamicStride, 0.0f);
      }
    }
  }
  env::Vec2 vel, acc;  // 0 without a track, as in the raw observation
  if (row.count > 0) {
    vel = bank.filter(row.slot[0]).velocity();
    acc = bank.filter(row.slot[0]).acceleration();
  }
  state[env::kObsNearestVelAcc + 0] = static_cast<float>(vel.x * inv_vmax_);
  state[env::kObsNearestVelAcc + 1] = static_cast<float>(vel.y * inv_vmax_);
  state[env::kObsNearestVelAcc + 2] = static_cast<float>(acc.x * inv_umax_);
  state[env::kObsNearestVelAcc + 3] = static_cast<float>(acc.y * inv_umax_);
}

void PerceptionPipeline::WriteFuture(const TrackBank& bank, const env::SensorFrame& frame, const RowScratch& row,
                                     float* state, std::array<TrackPrediction, kSlots>* kept,
                                     std::array<uint8_t, kSlots>* kept_valid) const {
  float* positions = state + layout_.future_positions_offset();
  float* confidences = state + layout_.future_confidences_offset();
  for (int k = 0; k < kSlots; ++k) {
    if (k >= row.count) {
      positions[2 * k] = positions[2 * k + 1] = sentinel_;
      confidences[k] = 0.0f;
      continue;
    }
    const PagKalmanFilter& filter = bank.filter(row.slot[k]);
    env::Vec2 future;
    double confidence;
    if (predictor_ == nullptr) {
      const Extrapolation e = FilterExtrapolation(filter, fusion_);
      future = e.position;
      confidence = e.confidence;
    } else {
      const TrackPrediction& p = predictions_[row.first_prediction + k];
      if (layout_.filtered) {
        const FusedPrediction f = FusePrediction(filter, p.position, p.confidence, fusion_);
        future = f.fused;
        confidence = f.confidence;
      } else {
        future = p.position;  // no PAG-KF: the prediction as it is
        confidence = p.confidence;
      }
    }
    (*kept)[row.slot[k]] = {future, confidence};
    (*kept_valid)[row.slot[k]] = 1;
    const env::Vec2 r = future - frame.uav_pos;
    positions[2 * k] = static_cast<float>(r.x * inv_arena_);
    positions[2 * k + 1] = static_cast<float>(r.y * inv_arena_);
    confidences[k] = static_cast<float>(confidence);
  }
}

void PerceptionPipeline::Process(const PipelineRows& rows, float* states) {
  const int sd = state_dim();
  const int od = obs_dim();
  if (static_cast<int>(rows_.size()) < rows.n) rows_.resize(rows.n);  // grows to the largest batch once
  for (int j = 0; j < rows.n; ++j) {
    const int copy = rows.copies[j];
    EnsureCopy(copy);
    DTD3_CHECK(!in_call_[copy]) << "copy " << copy << " appears twice in one Process call";
    in_call_[copy] = 1;
    kept_valid_[copy].fill(0);
    if (rows.episode_start[j]) {
      banks_[copy].Reset();
      started_[copy] = 1;
    }
    DTD3_CHECK(started_[copy]) << "copy " << copy << ": its first row must start an episode";
    const env::SensorFrame& frame = *rows.frames[j];
    banks_[copy].Step(frame.tracks.data(), static_cast<int>(frame.tracks.size()));
    float* state = states + static_cast<size_t>(j) * sd;
    std::memcpy(state, rows.obs + static_cast<size_t>(j) * od, od * sizeof(float));
    if (layout_.raw()) continue;
    OrderTracks(banks_[copy], frame, &rows_[j]);
    if (layout_.filtered) WriteFiltered(banks_[copy], frame, rows_[j], state);
  }
  for (int j = 0; j < rows.n; ++j) in_call_[rows.copies[j]] = 0;
  if (!layout_.future) return;

  if (predictor_ != nullptr) {
    // Every track of every row in one list: one predictor call per tick.
    int total = 0;
    for (int j = 0; j < rows.n; ++j) total += rows_[j].count;
    if (static_cast<int>(predictor_tracks_.size()) < total) {
      predictor_tracks_.resize(total);
      predictions_.resize(total);
    }
    int t = 0;
    for (int j = 0; j < rows.n; ++j) {
      const TrackBank& bank = banks_[rows.copies[j]];
      rows_[j].first_prediction = t;
      for (int k = 0; k < rows_[j].count; ++k, ++t) {
        const int s = rows_[j].slot[k];
        predictor_tracks_[t] = {rows.copies[j], bank.track_id(s), rows.episode_start[j] != 0, &bank.filter(s),
                                FindReport(*rows.frames[j], bank.track_id(s))};
      }
    }
    predictor_->Predict(predictor_tracks_.data(), total, predictions_.data());
  }
  for (int j = 0; j < rows.n; ++j) {
    const int copy = rows.copies[j];
    WriteFuture(banks_[copy], *rows.frames[j], rows_[j], states + static_cast<size_t>(j) * sd, &kept_[copy],
                &kept_valid_[copy]);
  }
}

int PerceptionPipeline::TrackEstimates(int copy, env::TrackEstimate* out, int capacity) const {
  if (copy < 0 || copy >= static_cast<int>(banks_.size()) || !started_[copy]) return 0;
  const TrackBank& bank = banks_[copy];
  const int n = std::min(bank.size(), capacity);
  for (int s = 0; s < n; ++s) {
    env::TrackEstimate& e = out[s];
    e.track_id = bank.track_id(s);
    e.estimate = bank.filter(s).position();
    e.has_prediction = kept_valid_[copy][s] != 0;
    e.predicted = e.has_prediction ? kept_[copy][s].position : env::Vec2{};
    e.confidence = e.has_prediction ? kept_[copy][s].confidence : 0.0;
  }
  return n;
}

std::unique_ptr<ObservationPipeline> MakeObservationPipeline(const config::Config& config, int expected_copies,
                                                             TrackPredictor* predictor) {
  if (policy::PolicyStateLayoutFor(config).raw()) {
    DTD3_CHECK(predictor == nullptr) << "a track predictor was given but perception.atrem is false";
    return std::make_unique<IdentityPipeline>(env::ObservationDim(config.env()));
  }
  return std::make_unique<PerceptionPipeline>(config, expected_copies, predictor);
}

}  // namespace dtd3::perception
