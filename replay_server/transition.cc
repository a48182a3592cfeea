#include "replay_server/transition.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

namespace dtd3::replay {

namespace {

// Whether any of x[0, kBlock) is not finite: its exponent bits all ones
// (inf or NaN). Integer operations over a block of constant length, so that
// -O2's cheap vectoriser takes the loop (SSE2: and, compare, or); the float
// form `!(fabs(x) <= FLT_MAX)` over a variable range stayed scalar and was
// two thirds of the replay server's ingest thread (docs/BENCHMARKS.md).
constexpr int64_t kBlock = 256;
constexpr uint32_t kExponent = 0x7f800000u;

bool BlockHasNonFinite(const float* x) {
  uint32_t bits[kBlock];
  std::memcpy(bits, x, sizeof bits);
  uint32_t any = 0;
  for (int64_t i = 0; i < kBlock; ++i) any |= static_cast<uint32_t>((bits[i] & kExponent) == kExponent);
  return any != 0;
}

// Index of the first non-finite value in x[0, n), or -1. This runs on every
// inserted batch.
int64_t FirstNonFinite(const float* x, int64_t n) {
  int64_t begin = 0;
  for (; begin + kBlock <= n; begin += kBlock) {
    if (BlockHasNonFinite(x + begin)) break;  // find it below
  }
  for (int64_t i = begin; i < n; ++i) {
    if (!std::isfinite(x[i])) return i;
  }
  return -1;
}

// A batch field's values: floats must be finite, flags 0 or 1.
Status CheckField(const float* x, int64_t size, int64_t dim, const char* field) {
  const int64_t bad = FirstNonFinite(x, size * dim);
  if (bad < 0) return Status::Ok();
  std::ostringstream os;
  os << "transitions[" << bad / dim << "]." << field;
  if (dim > 1) os << "[" << bad % dim << "]";
  os << " (" << x[bad] << ") must be finite";
  return Status::InvalidArgument(os.str());
}

Status CheckField(const uint8_t* x, int64_t size, int64_t dim, const char* field) {
  for (int64_t i = 0; i < size * dim; ++i) {
    if (x[i] > 1) {
      return Status::InvalidArgument("transitions[" + std::to_string(i) + "]." + field + " (" + std::to_string(x[i]) +
                                     ") must be 0 or 1");
    }
  }
  return Status::Ok();
}

Status CheckShape(const TransitionShape& got, const TransitionShape& expected, const char* what) {
  if (got == expected) return Status::Ok();
  std::ostringstream os;
  os << what << " shape (obs_dim " << got.obs_dim << ", act_dim " << got.act_dim << ") must equal the table's (obs_dim "
     << expected.obs_dim << ", act_dim " << expected.act_dim << ")";
  return Status::InvalidArgument(os.str());
}

}  // namespace

int64_t TransitionShape::BytesPerTransition() const {
  int64_t bytes = 0;
#define DTD3_X(name, type, width) bytes += static_cast<int64_t>(sizeof(type)) * Width(dds::FieldWidth::width);
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
  return bytes;
}

Status ValidateTransitions(const TransitionSpan& s, const TransitionShape& expected) {
  if (Status st = CheckShape(s.shape, expected, "transitions"); !st.ok()) return st;
  if (s.size < 0) return Status::InvalidArgument("transitions size (" + std::to_string(s.size) + ") must be >= 0");
  if (s.size == 0) return Status::Ok();
#define DTD3_X(name, type, width) \
  if (s.name == nullptr) return Status::InvalidArgument("transitions." #name " is null: every array must be non-null");
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
#define DTD3_X(name, type, width)                                                               \
  if (Status st = CheckField(s.name, s.size, expected.Width(dds::FieldWidth::width), #name); !st.ok()) { \
    return st;                                                                                  \
  }
  DTD3_TRANSITION_FIELDS(DTD3_X)
#undef DTD3_X
  return Status::Ok();
}

Status ValidateOutput(const MutableTransitionSpan& s, const TransitionShape& expected) {
  if (Status st = CheckShape(s.shape, expected, "output"); !st.ok()) return st;
#define DTD3_X(name, type, width) \
  if (s.name == nullptr) return Status::InvalidArgument("output." #name " is null: every array must be non-null");
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
  return Status::Ok();
}

// Each field's vector is size * its width (the member initialisers follow
// the declaration order, which is the list's).
TransitionBatch::TransitionBatch(int64_t size, TransitionShape shape)
    :
#define DTD3_X(name, type, width) name(size * shape.Width(dds::FieldWidth::width)),
      DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
      size_(size),
      shape_(shape) {
}

namespace {

// A view of type S over every field vector of `b` (const or not).
template <typename S, typename B>
S SpanOver(B& b, int64_t size, const TransitionShape& shape) {
  S s;
  s.size = size;
  s.shape = shape;
#define DTD3_X(name, type, width) s.name = b.name.data();
  DTD3_TRANSITION_STORED_FIELDS(DTD3_X)
#undef DTD3_X
  return s;
}

}  // namespace

TransitionSpan TransitionBatch::Span() const { return SpanOver<TransitionSpan>(*this, size_, shape_); }

MutableTransitionSpan TransitionBatch::MutableSpan() { return SpanOver<MutableTransitionSpan>(*this, size_, shape_); }

}  // namespace dtd3::replay
