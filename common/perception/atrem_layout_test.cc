// atrem_layout.h, which both AtremPredictor builds take their layout from,
// against the LibTorch AtremPredictor. Its constructor DTD3_CHECKs that the
// torch module's named_parameters() are exactly AtremParameterShapes (names,
// order, shapes), so building one per shape below is that comparison; the
// rest checks what the predictor reports and the hash every build before
// atrem_layout.h wrote into its model directories.
#include "common/perception/atrem_layout.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "common/config/config.h"
#include "common/perception/atrem.h"
#include "common/perception/atrem_inference.h"
#include "common/util/fnv1a.h"

namespace dtd3::perception {
namespace {

TEST(AtremLayoutTest, IsTheLibTorchModules) {
  const config::Config c = config::LoadConfig(std::string(DTD3_SOURCE_DIR) + "/deploy/configs/s3d5.textproto", {});
  const AtremShape s3d5 = AtremShape::FromConfig(c.perception(), c.env());
  for (const AtremShape& shape : {AtremShape::Default(), s3d5, AtremShape{4, 8, 6, 3, 2, 0.5, 1.5}}) {
    const AtremPredictor torch_predictor(shape, 2);  // checks the module against the layout
    const std::vector<util::ParameterShape> layout = AtremParameterShapes(shape);
    std::vector<std::string> names;
    for (const util::ParameterShape& p : layout) names.push_back(p.name);
    EXPECT_EQ(torch_predictor.ParameterNames(), names) << shape.DebugString();
    EXPECT_EQ(AtremParameterNames(shape), names);
    EXPECT_EQ(torch_predictor.num_parameters(), util::CountParameters(layout)) << shape.DebugString();
    EXPECT_EQ(AtremParameterCount(shape), util::CountParameters(layout)) << shape.DebugString();
    EXPECT_EQ(torch_predictor.FlatParameters().size(), util::CountParameters(layout));
    EXPECT_EQ(torch_predictor.LayoutHash(), AtremLayoutHash(shape));
    const auto inference_layout = AtremInference::ParameterLayout(shape);
    ASSERT_EQ(inference_layout.size(), layout.size());
    for (size_t i = 0; i < layout.size(); ++i) {
      EXPECT_EQ(inference_layout[i].first, layout[i].name);
      EXPECT_EQ(inference_layout[i].second, layout[i].numel());
    }
  }
  // The manifest `dtd3 pretrain-atrem` wrote for s3d5 before this layout
  // existed (layout_hash, floats): old model directories still load.
  EXPECT_EQ(AtremLayoutHash(s3d5), 4383552894467901887u);
  EXPECT_EQ(AtremParameterCount(s3d5), 37123u);
}

// The string of the header for a small shape, written out by hand.
TEST(AtremLayoutTest, HashesTheDocumentedString) {
  const AtremShape shape{2, 4, 3, 2, 4, 0.5, 2.0};  // E = 6
  const std::string layout =
      "atrem:v1;T=2;d=4;lstm=3;heads=2;h=4;dt=0.500000;scales=10.000000,2.000000,1.000000,4.000000;gate:6;"
      "embed_fc1.weight:4x6;embed_fc1.bias:4;embed_norm.weight:4;embed_norm.bias:4;embed_fc2.weight:4x4;"
      "embed_fc2.bias:4;lstm.weight_ih_l0:12x4;lstm.weight_hh_l0:12x3;lstm.bias_ih_l0:12;lstm.bias_hh_l0:12;"
      "lstm.weight_ih_l0_reverse:12x4;lstm.weight_hh_l0_reverse:12x3;lstm.bias_ih_l0_reverse:12;"
      "lstm.bias_hh_l0_reverse:12;attn_in_proj.weight:18x6;attn_in_proj.bias:18;attn_out_proj.weight:6x6;"
      "attn_out_proj.bias:6;head_fc1.weight:4x6;head_fc1.bias:4;head_fc2.weight:3x4;head_fc2.bias:3;";
  EXPECT_EQ(AtremLayoutHash(shape), util::Fnv1a(layout));
  EXPECT_EQ(AtremPredictor(shape).LayoutHash(), util::Fnv1a(layout));
}

}  // namespace
}  // namespace dtd3::perception
