#pragma once
// Layer core: config, CLI shape, logging, progress, thread pool, PolarGrid, CameraRig, images,
// JSON, atomic writes. Never knows about scenes, datasets, networks or navigation.
//
// Crash-safety hooks. The kill tests need to kill a process at moments a timer cannot hit
// reliably (half of a checkpoint on disk, between a checkpoint and its metrics line). With
//   SMARTWAY_KILL_AT="<point>[@<n>]"
// in the environment the process kills itself with SIGKILL the n-th time (default: the first) it
// passes killPoint("<point>"); without it killPoint is a cheap no-op. A <point> ending in '*'
// matches every point that starts with the rest ("append:*@5": the fifth append to any file).
// Points: "write:<file name>" (half of an atomic write's bytes are in the temporary file),
// "renamed:<file name>" (an atomic write or an HDF5 file has just landed), "append:<file name>"
// (half of a line appended to a .jsonl file is on disk; or one more sample is in an HDF5 file).
#include <string_view>

namespace smartway::core {

/// Kills this process with SIGKILL if SMARTWAY_KILL_AT names `point` and this is its n-th pass.
void killPoint(std::string_view point);

}  // namespace smartway::core
