// Includes only the layers below scoring.
#include "base/utf8.h"
#include "uavfarm/v1/task.pb.h"
