// scoring may not include the episode loop: the include below crosses a layer upward.
#include "absl/strings/string_view.h"
#include "sim_worker/episode/closed_loop.h"
