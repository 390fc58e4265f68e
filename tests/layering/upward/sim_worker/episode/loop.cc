// Downward includes only: these are not violations.
#include <vector>
#include "absl/status/status.h"
#include "scoring/match.h"
#include "sim_worker/script/value.h"
#include "uavfarm/v1/task.pb.h"
