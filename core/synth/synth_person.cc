#include "core/synth/synth_person.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace posestream::core {
namespace {

Eigen::Matrix3d FrameFromForward(const Vec3& forward) {
  const Vec3 y = forward.normalized();
  Vec3 z = Vec3::UnitZ() - y.z() * y;
  z = z.norm() > 1e-6 ? Vec3(z.normalized()) : Vec3::UnitX();
  Eigen::Matrix3d r;
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

}  // namespace

bool IntersectCapsule(const Capsule& c, const Vec3& o, const Vec3& d, double* t,
                      Vec3* n) {
  const Vec3 ba = c.b - c.a, oa = o - c.a;
  const double baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa),
               rdoa = d.dot(oa), oaoa = oa.dot(oa);
  const double r2 = c.radius * c.radius;
  const double qa = baba - bard * bard;
  const double qb = baba * rdoa - baoa * bard;
  const double qc = baba * oaoa - baoa * baoa - r2 * baba;
  double h = qb * qb - qa * qc;
  double hit = -1;
  if (h >= 0 && qa > 1e-12) {
    const double tt = (-qb - std::sqrt(h)) / qa;
    const double y = baoa + tt * bard;
    if (y > 0 && y < baba) hit = tt;
  }
  if (hit < 0) {
    // End spheres: the nearer of the two that the ray meets.
    for (const Vec3* centre : {&c.a, &c.b}) {
      const Vec3 oc = o - *centre;
      const double b = d.dot(oc), cc = oc.dot(oc) - r2;
      h = b * b - cc;
      if (h > 0) {
        const double tt = -b - std::sqrt(h);
        if (tt > 0 && (hit < 0 || tt < hit)) hit = tt;
      }
    }
  }
  if (hit <= 0) return false;
  *t = hit;
  const Vec3 p = o + hit * d, pa = p - c.a;
  const double k = std::clamp(pa.dot(ba) / baba, 0.0, 1.0);
  *n = (pa - k * ba).normalized();
  return true;
}

bool IntersectEllipsoid(const Ellipsoid& e, const Vec3& o, const Vec3& d,
                        double* t, Vec3* n) {
  const Vec3 ol = (e.axes.transpose() * (o - e.centre)).cwiseQuotient(e.semi);
  const Vec3 dl = (e.axes.transpose() * d).cwiseQuotient(e.semi);
  const double a = dl.dot(dl), b = ol.dot(dl), c = ol.dot(ol) - 1;
  const double h = b * b - a * c;
  if (h < 0) return false;
  const double tt = (-b - std::sqrt(h)) / a;
  if (tt <= 0) return false;
  *t = tt;
  const Vec3 pl = ol + tt * dl;
  *n = (e.axes * pl.cwiseQuotient(e.semi)).normalized();
  return true;
}

PersonSolids BuildPersonSolids(const WalkFrame& pose, const SynthBody& body) {
  PersonSolids solids;
  std::vector<Ellipsoid>& ellipsoids = solids.ellipsoids;
  std::vector<Capsule>& capsules = solids.capsules;
  const double s = body.height / 1750.0;
  const auto& j = pose.joints;
  const Eigen::Matrix3d& pr = pose.pelvis_rotation;
  const Eigen::Matrix3d& cr = pose.chest_rotation;
  ellipsoids.push_back({j.col(kPelvis) + pr * Vec3(0, -5, 15 * s), pr,
                        Vec3(160, 112, 150) * s, kTrousers});
  ellipsoids.push_back({j.col(kPelvis) + cr * Vec3(0, 0, 0.56 * body.spine), cr,
                        Vec3(168, 108, 255) * s, kShirt});
  capsules.push_back({j.col(kThorax),
                      j.col(kThorax) + 0.45 * (j.col(kHead) - j.col(kThorax)),
                      48 * s, kSkin});
  ellipsoids.push_back({j.col(kHead), cr, Vec3(78, 92, 112) * s, kSkin});
  ellipsoids.push_back({j.col(kHead) + cr * Vec3(0, -14, 24) * s, cr,
                        Vec3(83, 90, 100) * s, kHair});
  const int arms[2][3] = {{kLShoulder, kLElbow, kLWrist},
                          {kRShoulder, kRElbow, kRWrist}};
  const int legs[2][3] = {{kLHip, kLKnee, kLAnkle}, {kRHip, kRKnee, kRAnkle}};
  for (int side = 0; side < 2; ++side) {
    capsules.push_back(
        {j.col(arms[side][0]), j.col(arms[side][1]), 47 * s, kShirt});
    capsules.push_back(
        {j.col(arms[side][1]), j.col(arms[side][2]), 36 * s, kSkin});
    ellipsoids.push_back({pose.hand[side], cr, Vec3(32, 45, 55) * s, kSkin});
    capsules.push_back(
        {j.col(legs[side][0]), j.col(legs[side][1]), 74 * s, kTrousers});
    capsules.push_back(
        {j.col(legs[side][1]), j.col(legs[side][2]), 55 * s, kTrousers});
    const Vec3 toe = pose.toe[side], heel = pose.heel[side];
    const Eigen::Matrix3d foot = FrameFromForward(toe - heel);
    ellipsoids.push_back(
        {0.5 * (toe + heel) + foot * Vec3(0, 0, 38 * s), foot,
         Vec3(50 * s, 0.5 * (toe - heel).norm() + 12 * s, 40 * s), kShoes});
  }

  return solids;
}

Hit IntersectPerson(const PersonSolids& solids, const Vec3& o, const Vec3& d) {
  Hit best;
  double t;
  Vec3 n;
  for (const Ellipsoid& e : solids.ellipsoids) {
    if (IntersectEllipsoid(e, o, d, &t, &n) && t < best.t)
      best = {t, n, e.material};
  }
  for (const Capsule& c : solids.capsules) {
    if (IntersectCapsule(c, o, d, &t, &n) && t < best.t)
      best = {t, n, c.material};
  }
  return best;
}

}  // namespace posestream::core
