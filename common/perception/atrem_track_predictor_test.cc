// AtremTrackPredictor, the ATREM model directory and the front end that
// wires them into the pipeline. Untrained networks are enough here: these
// tests check bookkeeping (which history feeds which row), not accuracy
// (atrem_test.cc trains one).
#include "common/perception/atrem_track_predictor.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/env/uav_env.h"
#include "common/perception/atrem_model.h"
#include "common/perception/front_end.h"
#include "common/perception/pag_kf.h"

namespace dtd3::perception {
namespace {

AtremShape SmallShape() {
  AtremShape s = AtremShape::Default();
  s.history_steps = 4;
  s.embed_width = 8;
  s.lstm_hidden = 8;
  s.attention_heads = 2;
  return s;
}

// A filter following a straight line with a little curvature, one step per call.
struct Track {
  PagKalmanFilter filter;
  double t = 0;
  env::Vec2 Truth() const { return {3.0 * t + 0.1 * t * t, -1.0 * t}; }
  void Step() {
    t += 0.5;
    if (!filter.started()) return filter.Start(Truth());
    filter.Predict();
    filter.Update(Truth());
  }
};

// What the predictor should output for `history` (pushed by hand).
TrackPrediction Direct(AtremPredictor& net, const AtremHistory& history) {
  std::vector<float> row(net.shape().input_floats());
  history.Encode(row.data());
  float d[2], sigma, conf;
  net.Forward(row.data(), 1, {d, &sigma, &conf});
  return {{history.latest().pos.x + d[0], history.latest().pos.y + d[1]}, conf};
}

TEST(AtremTrackPredictorTest, EachTrackIdKeepsItsOwnHistoryWhateverTheOrder) {
  const AtremShape shape = SmallShape();
  AtremTrackPredictor predictor(shape, 3);
  AtremPredictor reference(shape, 3);
  Track a, b;
  b.t = 10;  // elsewhere on the line, another history
  AtremHistory ha(shape.history_steps), hb(shape.history_steps);
  for (int step = 0; step < 7; ++step) {
    a.Step();
    b.Step();
    ha.Push(TrackKinematics::FromFilter(a.filter));
    hb.Push(TrackKinematics::FromFilter(b.filter));
    // Copy 2's tracks 5 and 9, listed in an order that swaps every step.
    PredictorTrack tracks[2] = {{2, 5, step == 0, &a.filter, nullptr}, {2, 9, step == 0, &b.filter, nullptr}};
    if (step % 2 == 1) std::swap(tracks[0], tracks[1]);
    TrackPrediction out[2];
    predictor.Predict(tracks, 2, out);
    const TrackPrediction ea = Direct(reference, ha), eb = Direct(reference, hb);
    const TrackPrediction& oa = out[step % 2 == 1 ? 1 : 0];
    const TrackPrediction& ob = out[step % 2 == 1 ? 0 : 1];
    EXPECT_NEAR(oa.position.x, ea.position.x, 1e-4) << step;
    EXPECT_NEAR(oa.position.y, ea.position.y, 1e-4) << step;
    EXPECT_NEAR(ob.position.x, eb.position.x, 1e-4) << step;
    EXPECT_NEAR(oa.confidence, ea.confidence, 1e-6) << step;
  }
  EXPECT_EQ(predictor.forward_calls(), 7);
}

TEST(AtremTrackPredictorTest, AnEpisodeStartForgetsTheCopysHistoriesOnly) {
  const AtremShape shape = SmallShape();
  AtremTrackPredictor predictor(shape, 4);
  AtremPredictor reference(shape, 4);
  Track a, other;
  AtremHistory other_history(shape.history_steps);
  TrackPrediction out[2];
  for (int step = 0; step < 5; ++step) {
    a.Step();
    other.Step();
    other_history.Push(TrackKinematics::FromFilter(other.filter));
    PredictorTrack tracks[2] = {{0, 1, step == 0, &a.filter, nullptr}, {1, 1, step == 0, &other.filter, nullptr}};
    predictor.Predict(tracks, 2, out);
  }
  // Copy 0 restarts: its track 1 now has a one-state history; copy 1's
  // (the same track id) keeps all of its states.
  a.Step();
  other.Step();
  other_history.Push(TrackKinematics::FromFilter(other.filter));
  PredictorTrack tracks[2] = {{0, 1, true, &a.filter, nullptr}, {1, 1, false, &other.filter, nullptr}};
  predictor.Predict(tracks, 2, out);
  AtremHistory fresh(shape.history_steps);
  fresh.Push(TrackKinematics::FromFilter(a.filter));
  const TrackPrediction restarted = Direct(reference, fresh), kept = Direct(reference, other_history);
  EXPECT_NEAR(out[0].position.x, restarted.position.x, 1e-5);
  EXPECT_NEAR(out[0].position.y, restarted.position.y, 1e-5);
  EXPECT_NEAR(out[1].position.x, kept.position.x, 1e-5);
  EXPECT_NEAR(out[1].position.y, kept.position.y, 1e-5);
  // Keeping copy 1's history matters: its one-state input would differ.
  std::vector<float> row_fresh(shape.input_floats()), row_kept(shape.input_floats());
  AtremHistory other_latest(shape.history_steps);
  other_latest.Push(TrackKinematics::FromFilter(other.filter));
  other_latest.Encode(row_fresh.data());
  other_history.Encode(row_kept.data());
  EXPECT_NE(row_fresh, row_kept);
}

TEST(AtremModelTest, RoundTripGivesIdenticalPredictionsAndAMismatchIsRefusedByShape) {
  const std::string dir = (std::filesystem::path(::testing::TempDir()) / "dtd3_atrem_model_test").string();
  const AtremShape shape = SmallShape();
  AtremPredictor saved(shape, 11), loaded(shape, 12);
  ASSERT_TRUE(SaveAtremModel(dir, saved, "test").ok());
  EXPECT_EQ(ReadAtremModelInfo(dir)->note, "test");
  EXPECT_NE(loaded.FlatParameters(), saved.FlatParameters());
  ASSERT_TRUE(LoadAtremModel(dir, &loaded).ok());
  EXPECT_EQ(loaded.FlatParameters(), saved.FlatParameters());

  AtremShape wider = shape;
  wider.lstm_hidden = 16;
  AtremPredictor other(wider, 1);
  const std::vector<float> before = other.FlatParameters();
  const util::Status other_shape = LoadAtremModel(dir, &other);
  EXPECT_EQ(other_shape.code(), util::StatusCode::kFailedPrecondition) << "loaded a model of another shape";
  EXPECT_NE(other_shape.message().find("lstm"), std::string::npos) << other_shape;
  EXPECT_EQ(other.FlatParameters(), before);
  const util::Status missing = LoadAtremModel(dir + "_missing", &loaded);
  EXPECT_EQ(missing.code(), util::StatusCode::kNotFound) << missing;
  EXPECT_NE(missing.message().find("dtd3 pretrain-atrem --out"), std::string::npos) << missing;
  std::filesystem::resize_file(dir + "/atrem.bin", 8);
  EXPECT_EQ(LoadAtremModel(dir, &loaded).code(), util::StatusCode::kDataLoss);
  std::filesystem::remove_all(dir);
}

TEST(PerceptionFrontEndTest, AtremOnRunsTheLoadedNetworkInThePipeline) {
  const std::string dir = (std::filesystem::path(::testing::TempDir()) / "dtd3_front_end_test").string();
  config::Config off = config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/s3d5.textproto",
                                          {"perception.pag_kf=true"});
  config::Config on = off;
  on.mutable_perception()->set_atrem(true);
  on.mutable_perception()->set_atrem_init(dir);
  try {
    MakePerceptionFrontEnd(on, 1);  // no model there yet: a start-up error naming the setting
    ADD_FAILURE() << "built a front end without its model";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("perception.atrem_init (" + dir + ") cannot be loaded"), std::string::npos)
        << e.what();
  }
  AtremPredictor net(AtremShape::FromConfig(on.perception(), on.env()), 5);
  ASSERT_TRUE(SaveAtremModel(dir, net, "front end test").ok());
  const auto with_atrem = MakePerceptionFrontEnd(on, 1);
  const auto without = MakePerceptionFrontEnd(off, 1);
  ASSERT_EQ(with_atrem->state_dim(), without->state_dim());

  env::UavEnv env(on.env());
  std::vector<float> obs(env.obs_dim()), a(with_atrem->state_dim()), b(without->state_dim());
  env.Reset(7, obs.data());
  int copy = 0;
  uint8_t start = 1;
  const env::SensorFrame* frame = &env.sensor();
  with_atrem->Process({1, &copy, obs.data(), &frame, &start}, a.data());
  without->Process({1, &copy, obs.data(), &frame, &start}, b.data());
  // Same filtered block, different future block (the untrained network's
  // predictions are not the filter's extrapolation).
  const int differing = [&] {
    int n = 0;
    for (size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
    return n;
  }();
  EXPECT_GT(differing, 0);
  EXPECT_LE(differing, 15);  // only the 5 future positions (x, y) and 5 confidences
  // The front end hands out the fused predictions it wrote (what --render
  // draws): each track's, nearest slot first in the state.
  std::array<env::TrackEstimate, 5> beliefs;
  ASSERT_EQ(with_atrem->TrackEstimates(0, beliefs.data(), 5), 5);
  const int d = env.obs_dim();
  const double arena = on.env().arena_size_m();
  int matched = 0;
  for (const env::TrackEstimate& e : beliefs) {
    ASSERT_TRUE(e.has_prediction);
    for (int k = 0; k < 5; ++k) {
      const bool same = std::abs((e.predicted.x - frame->uav_pos.x) / arena - a[d + 2 * k]) < 1e-6 &&
                        std::abs((e.predicted.y - frame->uav_pos.y) / arena - a[d + 2 * k + 1]) < 1e-6 &&
                        std::abs(e.confidence - a[d + 10 + k]) < 1e-6;
      matched += same;
    }
  }
  EXPECT_EQ(matched, 5);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dtd3::perception
