#include "common/env/types.h"

namespace dtd3::env {

const char* IntentName(Intent intent) {
  switch (intent) {
    case Intent::kPursuit:
      return "PURSUIT";
    case Intent::kIntercept:
      return "INTERCEPT";
    case Intent::kPatrol:
      return "PATROL";
    case Intent::kErratic:
      return "ERRATIC";
    case Intent::kAmbush:
      return "AMBUSH";
  }
  return "UNKNOWN";
}

const char* OutcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kGoal:
      return "goal";
    case Outcome::kCollision:
      return "collision";
    case Outcome::kOutOfBounds:
      return "out_of_bounds";
    case Outcome::kTimeout:
      return "timeout";
  }
  return "unknown";
}

}  // namespace dtd3::env
