#pragma once
// Layer eval: metrics as pure functions of arrays and paths. Never reads files, renders or runs
// networks.
//
// VLN-CE episode metrics (docs/reference.md section 7), from the agent's path and the geodesic
// distances the caller measured on the navmesh (this layer knows no navmesh):
//   TL    path length: sum of the Euclidean lengths of the agent's steps, metres
//   NE    geodesic distance from the final position to the goal, metres
//   OSR   some measured position was within the success radius (geodesic)
//   SR    success (MetricRules: with or without STOP, `<` or `<=` the radius)
//   SPL   SR * d0 / max(d0, TL), d0 the start's geodesic distance to the goal
//   nDTW  exp(-DTW(path, reference) / (|reference| * 3.0)), DTW with Euclidean point distances
//         over the dense reference locations: exact, or the `fastdtw` package's approximation in
//         either of its two implementations (they break ties differently)
//   SDTW  SR * nDTW
// Which positions count for NE / OSR, `<` or `<=`, STOP or not and which DTW: MetricRules, one
// rule set per protocol family (nav/runner.h names the upstream file of each rule).
//   collisions  share of the 0.25 m forward sub-steps that collided (Open-Nav) and their count
//   steps_taken env steps, STOP included, as habitat's StepsTaken measure counts them (stepsTaken)
// Aggregates are means over episodes; OSR, SR, SPL, nDTW, SDTW in percent as Table I prints them.
#include <cstdint>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/geometry.h"

namespace smartway::eval {

enum class DtwMethod {
  kExact,      ///< exact DTW (ours: the quantity fastdtw approximates)
  kFastdtw,    ///< `fastdtw` 0.3.x as `pip install` builds it: the Cython extension (_fastdtw.pyx):
               ///< its y-bounds window, ties to the diagonal, then left, then up
  kFastdtwPy,  ///< the same package's pure-Python fallback (fastdtw.py): a set-built window, ties
               ///< up, then left, then diagonal
};
inline constexpr core::EnumName<DtwMethod> kDtwMethodNames[] = {
    {DtwMethod::kExact, "exact"},
    {DtwMethod::kFastdtw, "fastdtw"},
    {DtwMethod::kFastdtwPy, "fastdtw_py"},
};
inline const char* dtwMethodName(DtwMethod method) {
  return core::enumName(kDtwMethodNames, method);
}

/// The rule families of a VLN run (`vln.protocol`; nav/runner.h states every rule and its
/// upstream line): VLN-CE's measures, ours after Open-Nav, the robot runs, SmartWay-Code's loop.
enum class Protocol { kVlnce, kOpenNav, kRobot, kSmartway };
inline constexpr core::EnumName<Protocol> kProtocolNames[] = {
    {Protocol::kVlnce, "vlnce"},
    {Protocol::kOpenNav, "opennav"},
    {Protocol::kRobot, "robot"},
    {Protocol::kSmartway, "smartway"},
};
inline const char* protocolName(Protocol protocol) {
  return core::enumName(kProtocolNames, protocol);
}

/// An episode's env steps as habitat's StepsTaken measure counts them, STOP included (one per
/// env.step: VLN-CE measures.py `StepsTaken`; SmartWay-Code 97af4df habitat_extensions/
/// measures.py:204-222, reported per episode and averaged at base_il_trainer.py:536 `metric
/// ['steps_taken'] = info['steps_taken']`). vlnce steps through low-level actions (15 deg turns,
/// 0.25 m steps, STOP): `actions`. smartway and robot step through SmartWay's high-level action
/// (habitat_extensions/nav.py MoveHighToLowActionEval: a whole move is one env step), so `moves`
/// (moves and backtracks walked) plus one for a STOP; opennav counts the same way (ours).
int stepsTaken(Protocol protocol, int actions, int moves, bool stop_called);
inline constexpr int kStepsTakenUnrecorded = -1;

/// How one protocol family turns a path into metrics.
struct MetricRules {
  bool success_needs_stop = true;  ///< SR needs the last action to be STOP
  bool inclusive = false;          ///< `d <= radius` (else `d < radius`) for SR and OSR
  bool endpoints_only = false;  ///< NE / OSR at the start and each move's end (else every position)
  bool dtw_drop_repeats =
      false;  ///< nDTW over the path with a position equal to the previous dropped
  DtwMethod dtw = DtwMethod::kExact;
};

struct VlnEpisodeInput {
  std::vector<core::Vec3> path;          ///< every position the agent occupied, start first
  std::vector<double> distance_to_goal;  ///< geodesic distance of each path position, metres
  std::vector<int> move_ends;            ///< path indices where each navigator move ended
  std::vector<core::Vec3> reference;     ///< dense ground-truth locations (~0.25 m apart)
  double start_distance = 0;             ///< d0, geodesic, metres
  double success_radius = 3.0;           ///< metres
  bool stop_called = false;
  int forward_steps = 0, collided_steps = 0;  ///< 0.25 m sub-steps and how many collided
  int steps_taken = 0;                        ///< env steps, STOP included (stepsTaken)
};

struct VlnEpisodeMetrics {
  double tl = 0, ne = 0;
  bool oracle_success = false, success = false;
  double spl = 0, ndtw = 0, sdtw = 0;
  double collision_rate = 0;  ///< collided / forward sub-steps, 0 without steps
  int collisions = 0;
  /// The input's; kStepsTakenUnrecorded in a record of a version before it was counted (eval_vln
  /// counts it again from the record's actions and steps, with stepsTaken).
  int steps_taken = kStepsTakenUnrecorded;
};

/// Exact dynamic-time-warping distance between two paths (Euclidean point distance, 3D).
double dtwDistance(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b);

struct DtwResult {
  double distance = 0;
  std::vector<std::pair<int, int>> path;  ///< the warping path, (index in a, index in b)
};
/// FastDTW (Salvador & Chan) as the `fastdtw` package computes it (kFastdtw or kFastdtwPy; what
/// VLN-CE and SmartWay call, radius 1): paths halved by averaging pairs (in double) until shorter
/// than radius + 2, full DTW there, then DTW inside the coarser path's window widened by
/// `radius`, level by level. >= the exact DTW distance; equal on short paths.
DtwResult fastDtw(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b,
                  DtwMethod variant, int radius = 1);
/// The DTW distance by `method` (kExact: dtwDistance).
double dtwDistanceBy(const std::vector<core::Vec3>& a, const std::vector<core::Vec3>& b,
                     DtwMethod method);

/// The metrics of one episode. An empty path, or distances that do not match it, is a programmer
/// error (std::logic_error): the runner builds both.
VlnEpisodeMetrics vlnEpisodeMetrics(const VlnEpisodeInput& input, const MetricRules& rules);

/// Means over episodes, with the keys of eval_vln's metrics.json.
struct VlnMetrics {
  double tl = 0, ne = 0, osr = 0, sr = 0, spl = 0, ndtw = 0, sdtw = 0;  ///< percent for osr..sdtw
  double collisions = 0;       ///< mean collision rate, percent
  double collision_count = 0;  ///< mean collisions per episode
  double steps_taken = 0;      ///< mean env steps per episode (stepsTaken)
  int64_t num_episodes = 0;
};

/// What a table says when `failed` episodes are left out of metrics over `finished` ones
/// (eval_vln's table.md, make_report's rows): "K of N episodes failed and are left out".
std::string failedEpisodesText(int64_t failed, int64_t finished);

class VlnMetricsAccumulator {
 public:
  void add(const VlnEpisodeMetrics& episode);
  VlnMetrics result() const;

 private:
  VlnMetrics sum_;
};

}  // namespace smartway::eval
