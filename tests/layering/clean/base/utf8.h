// base includes nothing of ours.
#include "absl/strings/string_view.h"
