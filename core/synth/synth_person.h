#ifndef POSESTREAM_CORE_SYNTH_SYNTH_PERSON_H_
#define POSESTREAM_CORE_SYNTH_SYNTH_PERSON_H_

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "core/synth/synth_motion.h"

namespace posestream::core {

// The synthetic person as solids (world mm): ellipsoids for the pelvis,
// chest, head, hair, hands and shoes, capsules for the neck and limbs. The
// scene renders them; the visibility measure casts rays at the same solids.
using Vec3 = Eigen::Vector3d;

struct Ellipsoid {
  Vec3 centre;
  Eigen::Matrix3d axes;  // columns: the semi-axes' directions (world)
  Vec3 semi;             // mm
  int material;
};
struct Capsule {
  Vec3 a, b;
  double radius;
  int material;
};
enum Material { kShirt = 0, kTrousers, kSkin, kHair, kShoes, kNumMaterials };

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  Vec3 normal;
  int material = -1;
};

struct PersonSolids {
  std::vector<Ellipsoid> ellipsoids;
  std::vector<Capsule> capsules;
};

// The solids of `pose` for `body` (their sizes scale with body.height).
PersonSolids BuildPersonSolids(const WalkFrame& pose, const SynthBody& body);

// Ray o + t d (d unit, world) against one solid: the entry distance t (mm) and
// the outward normal there; false when it misses or starts inside.
bool IntersectCapsule(const Capsule& c, const Vec3& o, const Vec3& d, double* t,
                      Vec3* n);
bool IntersectEllipsoid(const Ellipsoid& e, const Vec3& o, const Vec3& d,
                        double* t, Vec3* n);
// The nearest solid the ray meets (material -1 when none).
Hit IntersectPerson(const PersonSolids& solids, const Vec3& o, const Vec3& d);

}  // namespace posestream::core

#endif  // POSESTREAM_CORE_SYNTH_SYNTH_PERSON_H_
