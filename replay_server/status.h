// The replay core's names for the project's Status (common/util/status.h).
#ifndef DTD3_REPLAY_SERVER_STATUS_H_
#define DTD3_REPLAY_SERVER_STATUS_H_

#include "common/util/status.h"

namespace dtd3::replay {

using util::Status;
using util::StatusCode;
using util::StatusCodeName;

}  // namespace dtd3::replay

#endif  // DTD3_REPLAY_SERVER_STATUS_H_
