// The episode loop may include everything below it, through the layers it names.
#include "base/utf8.h"
#include "scoring/match.h"
#include "sim_worker/physics/world.h"
#include "sim_worker/script/value.h"
