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
#include "common/util/status.h"
#include "common/util/status_or.h"

namespace dtd3::perception {

struct AtremModelInfo {
  uint64_t layout_hash = 0;
  uint64_t floats = 0;
  std::string shape;  // AtremShape::DebugString of the saving network
  std::string note;   // e.g. "pretrain-atrem: 600 steps on 100 episodes of s3d5"
};

// INTERNAL on an I/O failure (an existing model at DIR stays).
[[nodiscard]] util::Status SaveAtremModel(const std::string& dir, const AtremPredictor& predictor,
                                          const std::string& note);

// Reads the manifest: NOT_FOUND naming the file (and how to write one)
// when there is none, DATA_LOSS for a malformed one.
[[nodiscard]] util::StatusOr<AtremModelInfo> ReadAtremModelInfo(const std::string& dir);

// Loads DIR's weights into `predictor`. As ReadAtremModelInfo when the
// directory is missing or malformed; FAILED_PRECONDITION naming both
// shapes when its layout (hash, size) is not the predictor's; DATA_LOSS
// for a truncated weights file. `predictor` is unchanged then.
[[nodiscard]] util::Status LoadAtremModel(const std::string& dir, AtremPredictor* predictor);

}  // namespace dtd3::perception

#endif  // DTD3_COMMON_PERCEPTION_ATREM_MODEL_H_
