#include "core/synth/synth_occluder.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace posestream::core {

bool IntersectPanel(const Panel& panel, const Eigen::Vector3d& o,
                    const Eigen::Vector3d& d, double* t, Eigen::Vector3d* n) {
  // Slabs in the panel's own axes: u along the face, v along the normal, z up.
  const Eigen::Vector3d normal(std::cos(panel.yaw), std::sin(panel.yaw), 0);
  const Eigen::Vector3d along(-normal.y(), normal.x(), 0);
  const Eigen::Vector3d rel =
      o - Eigen::Vector3d(panel.centre.x(), panel.centre.y(), 0);
  const Eigen::Vector3d axes[3] = {along, normal, Eigen::Vector3d::UnitZ()};
  const double lo[3] = {-panel.width / 2, -panel.thickness / 2, 0};
  const double hi[3] = {panel.width / 2, panel.thickness / 2, panel.height};
  double enter = 0, leave = std::numeric_limits<double>::infinity();
  int enter_axis = -1;
  double enter_sign = 1;
  for (int a = 0; a < 3; ++a) {
    const double p = axes[a].dot(rel), q = axes[a].dot(d);
    if (std::abs(q) < 1e-12) {
      if (p < lo[a] || p > hi[a]) return false;
      continue;
    }
    double t0 = (lo[a] - p) / q, t1 = (hi[a] - p) / q;
    double sign = -1;  // entering through the low face: normal points to -axis
    if (t0 > t1) {
      std::swap(t0, t1);
      sign = 1;
    }
    if (t0 > enter) {
      enter = t0;
      enter_axis = a;
      enter_sign = sign;
    }
    leave = std::min(leave, t1);
    if (enter > leave) return false;
  }
  if (enter_axis < 0) return false;  // the ray starts inside
  *t = enter;
  *n = enter_sign * axes[enter_axis];
  return true;
}

}  // namespace posestream::core
