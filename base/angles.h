// Angles in degrees wrapped the way the farm means them: a turn or a heading difference in
// (-180, 180], and a heading (compass yaw, clockwise from north) in [0, 360).
//
// The (-180, 180] convention: a half turn is +180 and -180 is the same turn, so it maps to +180
// (the published wrapper reports headings in that range, and matching compares turns in it).
//
// Both are fmod-based, so an input of any size wraps in one step, and they follow fmod at the
// edges: -0 (and any negative multiple of 360) gives -0, which compares equal to 0; +-inf and
// NaN give NaN. Callers that need another rule for non-finite input check it first.
#ifndef UAVFARM_BASE_ANGLES_H_
#define UAVFARM_BASE_ANGLES_H_

namespace uavfarm::base {

// `deg` wrapped to (-180, 180]: 180 and -180 give 180, 540 and -540 give 180, 190 gives -170.
// Exact (no rounding): the result differs from `deg` by a multiple of 360.
double WrapDeg180(double deg);

// `deg` wrapped to [0, 360): 360 gives 0, -90 gives 270. A negative input's result is rounded
// to a double near 360 (steps of 2^-44), so a negative input within 2^-45 of a multiple of 360
// gives 0, never 360.
double WrapDeg360(double deg);

}  // namespace uavfarm::base

#endif  // UAVFARM_BASE_ANGLES_H_
