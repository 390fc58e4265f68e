// Comparing a secret someone offers (a bearer token) with the one the process holds, in time
// that does not depend on where they differ, so a client cannot find the token a byte at a time
// by timing refusals.
//
// What the timing may still tell: the length of the offered string (the caller knows it
// anyway) and whether the lengths differ. The expected secret's length is not a loop bound, so
// it leaks only through that equal/unequal answer; tokens are long random strings, for which
// knowing the length does not help.
#ifndef UAVFARM_BASE_SECRET_H_
#define UAVFARM_BASE_SECRET_H_

#include "absl/strings/string_view.h"

namespace uavfarm::base {

// True when `given` and `expected` are the same bytes (two empty strings are equal). Every
// byte of `given` is looked at whatever differs.
bool SecretEquals(absl::string_view given, absl::string_view expected);

}  // namespace uavfarm::base

#endif  // UAVFARM_BASE_SECRET_H_
