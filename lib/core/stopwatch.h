#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// The one way the toolkit times a part of its work: seconds of the steady clock (immune to the
// wall clock being set) since a point taken with SteadyClock::now().
#include <chrono>

namespace smartway::core {

using SteadyClock = std::chrono::steady_clock;

inline double secondsSince(SteadyClock::time_point start) {
  return std::chrono::duration<double>(SteadyClock::now() - start).count();
}

}  // namespace smartway::core
