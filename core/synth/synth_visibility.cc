#include "core/synth/synth_visibility.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace posestream::core {

double VisibleFraction(const Camera& camera, const PersonSolids& solids,
                       const Panel* occluder, int samples) {
  const Calibration& cal = camera.calibration();
  // The person's extent in normalised image coordinates (Xc/Zc, Yc/Zc),
  // from each solid's bounding sphere.
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  auto extend = [&](const Vec3& centre, double radius) {
    const Vec3 c = camera.WorldToCamera(centre);
    if (c.z() <= radius + 1) return;  // reaches behind the camera: not seen
    const double r = radius / (c.z() - radius);
    x0 = std::min(x0, c.x() / c.z() - r);
    x1 = std::max(x1, c.x() / c.z() + r);
    y0 = std::min(y0, c.y() / c.z() - r);
    y1 = std::max(y1, c.y() / c.z() + r);
  };
  for (const Ellipsoid& e : solids.ellipsoids)
    extend(e.centre, e.semi.maxCoeff());
  for (const Capsule& c : solids.capsules)
    extend(0.5 * (c.a + c.b), 0.5 * (c.b - c.a).norm() + c.radius);
  if (!(x1 > x0 && y1 > y0)) return 0;
  const Eigen::Matrix3d to_world = cal.rotation.inverse();
  const Vec3 o = camera.centre();
  const double step = std::max(x1 - x0, y1 - y0) / samples;
  const double h = 1e-4;  // finite-difference step for the lens Jacobian
  double total = 0, visible = 0;
  for (double y = y0 + step / 2; y < y1; y += step) {
    for (double x = x0 + step / 2; x < x1; x += step) {
      const Vec3 d = (to_world * Vec3(x, y, 1)).normalized();
      const Hit hit = IntersectPerson(solids, o, d);
      if (hit.material < 0) continue;
      double u, v, ux, vx, uy, vy;
      DistortAndProject(cal, x, y, &u, &v);
      DistortAndProject(cal, x + h, y, &ux, &vx);
      DistortAndProject(cal, x, y + h, &uy, &vy);
      const double area =
          std::abs((ux - u) * (vy - v) - (vx - v) * (uy - u)) / (h * h);
      total += area;
      if (u < -0.5 || v < -0.5 || u >= camera.width() - 0.5 ||
          v >= camera.height() - 0.5)
        continue;
      double t;
      Vec3 n;
      if (occluder != nullptr && IntersectPanel(*occluder, o, d, &t, &n) &&
          t < hit.t)
        continue;
      visible += area;
    }
  }
  return total > 0 ? visible / total : 0.0;
}

}  // namespace posestream::core
