// observe and script sit side by side; neither may include the other.
#include "scoring/match.h"
#include "sim_worker/script/value.h"
