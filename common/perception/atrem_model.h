// An ATREM model directory: a trained AtremPredictor's weights on disk, as
// `dtd3 pretrain-atrem` writes them and perception.atrem_init reads them.
//
//   DIR/atrem_manifest.txt   "format dtd3-atrem-v1", then "key value" lines:
//                            layout_hash, floats, shape (AtremShape's
//                            DebugString), and what trained it (free text)
//   DIR/atrem.bin            `floats` float32 values, little-endian, in
//                            AtremPredictor::FlatParameters order
// Written atomically: built in DIR.tmp, then renamed over DIR (the old
// model, if any, is removed first), so a reader sees either no model or a
// complete one. Torch-free.
#ifndef DTD3_COMMON_PERCEPTION_ATREM_MODEL_H_
#define DTD3_COMMON_PERCEPTION_ATREM_MODEL_H_

#include <cstdint>
#include <string>
#include <vector>

#include "common/perception/atrem.h"

namespace dtd3::perception {

struct AtremModelInfo {
  uint64_t layout_hash = 0;
  uint64_t floats = 0;
  std::string shape;  // AtremShape::DebugString of the saving network
  std::string note;   // e.g. "pretrain-atrem: 600 steps on 100 episodes of s3d5"
};

// Throws std::runtime_error on I/O failure.
void SaveAtremModel(const std::string& dir, const AtremPredictor& predictor, const std::string& note);

// Reads the manifest. Throws std::runtime_error naming the file for a
// missing or malformed one.
AtremModelInfo ReadAtremModelInfo(const std::string& dir);

// Loads DIR's weights into `predictor`. Throws std::runtime_error when the
// directory is missing or malformed, or its layout (hash, size) is not the
// predictor's; the message names both shapes. `predictor` is unchanged then.
void LoadAtremModel(const std::string& dir, AtremPredictor* predictor);

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_ATREM_MODEL_H_
