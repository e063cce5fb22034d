#include "core/synth/synth_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/synth/synth_person.h"

namespace posestream::core {
namespace {

constexpr double kRoomHalf = 7000;    // walls at x, y = ±kRoomHalf (mm)
constexpr double kRoomHeight = 3200;  // ceiling (mm)
constexpr double kNoiseSigma = 2.5;   // sensor noise, grey levels
constexpr int kNoiseMargin = 64;      // px of slack for the random noise window

// Hash of integer lattice coordinates to [0, 1).
double Hash(int64_t x, int64_t y, int64_t z, uint64_t seed) {
  uint64_t h = seed ^ (static_cast<uint64_t>(x) * 0x8DA6B343u) ^
               (static_cast<uint64_t>(y) * 0xD8163841u) ^
               (static_cast<uint64_t>(z) * 0xCB1AB31Fu);
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  h ^= h >> 33;
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

double Smooth(double t) { return t * t * (3 - 2 * t); }

// Value noise in 2D, in [0, 1), with unit lattice spacing.
double ValueNoise2(double x, double y, uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const double tx = Smooth(x - fx), ty = Smooth(y - fy);
  const double a = Hash(ix, iy, 0, seed), b = Hash(ix + 1, iy, 0, seed);
  const double c = Hash(ix, iy + 1, 0, seed), d = Hash(ix + 1, iy + 1, 0, seed);
  return (a + (b - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty;
}

double Fbm2(double x, double y, uint64_t seed) {
  return 0.5 * ValueNoise2(x, y, seed) +
         0.3 * ValueNoise2(2.1 * x, 2.1 * y, seed + 1) +
         0.2 * ValueNoise2(4.3 * x, 4.3 * y, seed + 2);
}

double ValueNoise3(const Vec3& p, uint64_t seed) {
  const Vec3 f = p.array().floor();
  const int64_t ix = static_cast<int64_t>(f.x()),
                iy = static_cast<int64_t>(f.y()),
                iz = static_cast<int64_t>(f.z());
  const double tx = Smooth(p.x() - f.x()), ty = Smooth(p.y() - f.y()),
               tz = Smooth(p.z() - f.z());
  double acc = 0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w =
        (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) * (dz ? tz : 1 - tz);
    acc += w * Hash(ix + dx, iy + dy, iz + dz, seed);
  }
  return acc;
}

cv::Vec3f Bgr(double b, double g, double r) {
  return cv::Vec3f(static_cast<float>(b), static_cast<float>(g),
                   static_cast<float>(r));
}

// The colour of the room's surface at world point p (mm) hit on `surface`
// (0 floor, 1 ceiling, 2..5 walls).
cv::Vec3f RoomColour(const Vec3& p, int surface, uint64_t seed) {
  if (surface == 0) {
    const double tile = 500;
    const double tx = p.x() / tile, ty = p.y() / tile;
    const int64_t ix = static_cast<int64_t>(std::floor(tx)),
                  iy = static_cast<int64_t>(std::floor(ty));
    const double fx = tx - std::floor(tx), fy = ty - std::floor(ty);
    const double grout =
        std::min({fx, 1 - fx, fy, 1 - fy}) * tile < 10 ? 0.72 : 1.0;
    const double shade = (0.86 + 0.22 * Hash(ix, iy, 7, seed)) *
                         (0.9 + 0.2 * Fbm2(p.x() / 70, p.y() / 70, seed + 11));
    const double falloff =
        1.0 - 0.25 * std::min(1.0, std::hypot(p.x(), p.y()) / kRoomHalf);
    const double k = grout * shade * falloff;
    return Bgr(132 * k, 122 * k, 108 * k);  // a cool grey carpet
  }
  if (surface == 1) return Bgr(205, 208, 210);
  // Walls: a colour per wall, panel seams, a skirting board and a few posters.
  const double u = (surface == 2 || surface == 3) ? p.y() : p.x();
  const double z = p.z();
  const double hue = Hash(surface, 0, 3, seed);
  cv::Vec3f base =
      Bgr(150 + 60 * hue, 170 + 40 * Hash(surface, 1, 3, seed), 185 - 50 * hue);
  double k = 0.92 + 0.12 * Fbm2(u / 150, z / 150, seed + 5 + surface);
  if (std::fmod(std::abs(u) + 600, 1200) < 14) k *= 0.8;
  if (z < 130) {
    base = Bgr(185, 190, 196);  // a painted skirting board
  }
  for (int poster = 0; poster < 3; ++poster) {
    const double pu = -5000 + 10000 * Hash(surface, poster, 21, seed);
    const double pz = 1000 + 800 * Hash(surface, poster, 22, seed);
    const double w = 500 + 700 * Hash(surface, poster, 23, seed),
                 h = 400 + 600 * Hash(surface, poster, 24, seed);
    if (std::abs(u - pu) < w / 2 && std::abs(z - pz) < h / 2) {
      // Saturated colours, never skin-like: a poster should not look like a
      // face.
      static const cv::Vec3f kPosterColours[] = {
          Bgr(175, 70, 30),  Bgr(60, 150, 40),  Bgr(130, 40, 110),
          Bgr(150, 140, 20), Bgr(40, 190, 215), Bgr(60, 60, 60)};
      const int band = static_cast<int>(std::floor((z - pz + h / 2) / (h / 4)));
      base = kPosterColours[static_cast<int>(
                                6 * Hash(surface, poster, 31 + band, seed)) %
                            6];
      k = 0.95;
    }
  }
  return base * static_cast<float>(k);
}

double SegmentDistance2d(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double k =
      len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - a - k * ab).norm();
}

// Screen rectangle (px) that holds a sphere of `radius` mm around `centre`, or
// an empty rect when it reaches behind the camera.
cv::Rect ScreenBounds(const Camera& camera, const Vec3& centre, double radius) {
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner =
        centre + radius * Vec3(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1);
    const auto px = camera.Project(corner);
    if (!px) return cv::Rect();
    u0 = std::min(u0, px->x());
    v0 = std::min(v0, px->y());
    u1 = std::max(u1, px->x());
    v1 = std::max(v1, px->y());
  }
  const cv::Rect r(static_cast<int>(std::floor(u0)) - 3,
                   static_cast<int>(std::floor(v0)) - 3,
                   static_cast<int>(u1 - u0) + 8,
                   static_cast<int>(v1 - v0) + 8);
  return r & cv::Rect(0, 0, camera.width(), camera.height());
}

}  // namespace

SynthAppearance SynthAppearance::FromSeed(uint64_t seed) {
  SynthRng rng(Rng::Derive(seed, 77));
  // Saturated shirts and dark or blue trousers, as people wear them; the
  // palettes stay away from the room's beige floor.
  const cv::Vec3f shirts[] = {Bgr(40, 40, 180), Bgr(160, 90, 30),
                              Bgr(50, 140, 60), Bgr(30, 150, 200),
                              Bgr(120, 40, 120)};
  const cv::Vec3f trousers[] = {Bgr(90, 50, 30), Bgr(45, 45, 50),
                                Bgr(120, 80, 60)};
  SynthAppearance a;
  a.shirt = shirts[rng.Next() % 5];
  a.trousers = trousers[rng.Next() % 3];
  a.skin = Bgr(120 + 20 * rng.Uniform(), 150 + 20 * rng.Uniform(),
               200 + 20 * rng.Uniform());
  a.hair = Bgr(25, 30, 40 + 30 * rng.Uniform());
  a.shoes = Bgr(30, 30, 30);
  return a;
}

SceneRenderer::SceneRenderer(const Camera& camera, uint64_t scene_seed)
    : camera_(camera) {
  const int w = camera.width(), h = camera.height();
  rays_.resize(static_cast<std::size_t>(w) * h);
  floor_points_.resize(rays_.size());
  is_floor_.assign(rays_.size(), 0);
  background_.create(h, w, CV_8UC3);
  const Vec3 o = camera.centre();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Vec3 d = camera.PixelToWorldRay(Eigen::Vector2d(x, y));
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      rays_[i] = d.cast<float>();
      // Nearest surface of the room box.
      double best = std::numeric_limits<double>::infinity();
      int surface = 1;
      auto consider = [&](double t, int s) {
        if (t > 0 && t < best) {
          best = t;
          surface = s;
        }
      };
      if (d.z() < 0) consider(-o.z() / d.z(), 0);
      if (d.z() > 0) consider((kRoomHeight - o.z()) / d.z(), 1);
      if (d.x() > 0) consider((kRoomHalf - o.x()) / d.x(), 2);
      if (d.x() < 0) consider((-kRoomHalf - o.x()) / d.x(), 3);
      if (d.y() > 0) consider((kRoomHalf - o.y()) / d.y(), 4);
      if (d.y() < 0) consider((-kRoomHalf - o.y()) / d.y(), 5);
      const Vec3 p = o + best * d;
      if (surface == 0) {
        is_floor_[i] = 1;
        floor_points_[i] = p.cast<float>();
      }
      const cv::Vec3f c = RoomColour(p, surface, scene_seed);
      background_.at<cv::Vec3b>(y, x) = cv::Vec3b(
          cv::saturate_cast<uint8_t>(c[0]), cv::saturate_cast<uint8_t>(c[1]),
          cv::saturate_cast<uint8_t>(c[2]));
    }
  }
  cv::GaussianBlur(background_, background_, cv::Size(3, 3),
                   0.5);  // lens softness
  SynthRng rng(Rng::Derive(scene_seed, 5));
  noise_.create(h + kNoiseMargin, w + kNoiseMargin, CV_16SC3);
  for (int y = 0; y < noise_.rows; ++y) {
    cv::Vec3s* row = noise_.ptr<cv::Vec3s>(y);
    for (int x = 0; x < noise_.cols; ++x) {
      for (int c = 0; c < 3; ++c)
        row[x][c] =
            static_cast<int16_t>(std::lround(kNoiseSigma * rng.Normal()));
    }
  }
}

void SceneRenderer::AddNoise(cv::Mat* frame, SynthRng& rng) const {
  const int ox = static_cast<int>(rng.Next() % kNoiseMargin),
            oy = static_cast<int>(rng.Next() % kNoiseMargin);
  const double gain = 1.0 + 0.004 * rng.Normal();
  cv::Mat wide;
  frame->convertTo(wide, CV_16SC3, gain);
  wide += noise_(cv::Rect(ox, oy, frame->cols, frame->rows));
  wide.convertTo(*frame, CV_8UC3);
}

cv::Mat SceneRenderer::RenderEmpty(SynthRng& rng) const {
  cv::Mat frame = background_.clone();
  AddNoise(&frame, rng);
  return frame;
}

void SceneRenderer::DrawPanel(const Panel& panel, const cv::Rect& person_roi,
                              const std::vector<Hit>& person_hits,
                              cv::Mat* frame) const {
  const Vec3 o = camera_.centre();
  const Vec3 middle(panel.centre.x(), panel.centre.y(), panel.height / 2);
  const cv::Rect box = ScreenBounds(
      camera_, middle, 0.5 * std::hypot(panel.width, panel.height));
  const Vec3 light = Vec3(-0.35, -0.25, 1.0).normalized();
  const int w = camera_.width();
  for (int y = box.y; y < box.y + box.height; ++y) {
    cv::Vec3b* row = frame->ptr<cv::Vec3b>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      const Vec3 d = rays_[static_cast<std::size_t>(y) * w + x].cast<double>();
      double t;
      Vec3 n;
      if (!IntersectPanel(panel, o, d, &t, &n)) continue;
      if (person_roi.contains(cv::Point(x, y))) {
        const Hit& hit =
            person_hits[static_cast<std::size_t>(y - person_roi.y) *
                            person_roi.width +
                        (x - person_roi.x)];
        if (hit.material >= 0 && hit.t < t) continue;  // the person is nearer
      }
      // Flat board with a faint vertical grain, lit like the person.
      const Vec3 p = o + t * d;
      const double grain =
          0.9 + 0.2 * Fbm2((p.x() + p.y()) / 40.0, p.z() / 600.0, 4242);
      const double k = (0.55 + 0.35 * std::abs(n.dot(light))) * grain;
      for (int c = 0; c < 3; ++c)
        row[x][c] = cv::saturate_cast<uint8_t>(panel.colour[c] * k);
    }
  }
}

cv::Mat SceneRenderer::RenderPerson(const WalkFrame& pose,
                                    const SynthBody& body,
                                    const SynthAppearance& look, SynthRng& rng,
                                    const Panel* occluder) const {
  const double s = body.height / 1750.0;
  const auto& j = pose.joints;
  const PersonSolids solids = BuildPersonSolids(pose, body);
  const std::vector<Ellipsoid>& ellipsoids = solids.ellipsoids;
  const std::vector<Capsule>& capsules = solids.capsules;

  cv::Mat frame = background_.clone();
  const int w = camera_.width();
  const Vec3 o = camera_.centre();

  // Soft shadow on the floor from a light above and behind the camera side.
  const Vec3 light = Vec3(-0.35, -0.25, 1.0).normalized();
  struct Segment {
    Eigen::Vector2d a, b;
    double radius;
  };
  std::vector<Segment> shadow;
  auto cast = [&light](const Vec3& p) -> Eigen::Vector2d {
    return (p - (p.z() / light.z()) * light).head<2>();
  };
  for (const Capsule& c : capsules)
    shadow.push_back({cast(c.a), cast(c.b), c.radius});
  shadow.push_back({cast(j.col(kPelvis)), cast(j.col(kThorax)), 150 * s});
  shadow.push_back({cast(j.col(kThorax)), cast(j.col(kHead)), 85 * s});
  for (int side = 0; side < 2; ++side)
    shadow.push_back({cast(pose.heel[side]), cast(pose.toe[side]), 45 * s});
  const Eigen::Vector2d foot_centre =
      0.5 * (cast(pose.toe[0]) + cast(pose.toe[1]));
  const Eigen::Vector2d shadow_centre =
      0.5 * (foot_centre + cast(j.col(kHead)));
  const double shadow_reach =
      0.5 * (foot_centre - cast(j.col(kHead))).norm() + 400;
  cv::Rect shadow_rect = ScreenBounds(
      camera_, Vec3(shadow_centre.x(), shadow_centre.y(), 0), shadow_reach);
  const double soft = 80 * s;
  for (int y = shadow_rect.y; y < shadow_rect.y + shadow_rect.height; ++y) {
    cv::Vec3b* row = frame.ptr<cv::Vec3b>(y);
    for (int x = shadow_rect.x; x < shadow_rect.x + shadow_rect.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      if (!is_floor_[i]) continue;
      const Eigen::Vector2d g = floor_points_[i].head<2>().cast<double>();
      if ((g - shadow_centre).norm() > shadow_reach) continue;
      double cover = 0;
      for (const Segment& seg : shadow) {
        const double d = SegmentDistance2d(g, seg.a, seg.b) - seg.radius;
        cover = std::max(
            cover, 1.0 - Smooth(std::clamp((d + soft) / (2 * soft), 0.0, 1.0)));
      }
      if (cover > 0) {
        const double k = 1.0 - 0.42 * cover;
        for (int c = 0; c < 3; ++c)
          row[x][c] = cv::saturate_cast<uint8_t>(row[x][c] * k);
      }
    }
  }

  // Ray-cast the person inside the union of the solids' screen rectangles.
  cv::Rect roi;
  std::vector<cv::Rect> rects_e, rects_c;
  for (const Ellipsoid& e : ellipsoids) {
    rects_e.push_back(ScreenBounds(camera_, e.centre, e.semi.maxCoeff()));
    roi |= rects_e.back();
  }
  for (const Capsule& c : capsules) {
    rects_c.push_back(ScreenBounds(camera_, 0.5 * (c.a + c.b),
                                   0.5 * (c.b - c.a).norm() + c.radius));
    roi |= rects_c.back();
  }
  roi = cv::Rect(roi.x - 2, roi.y - 2, roi.width + 4, roi.height + 4) &
        cv::Rect(0, 0, w, camera_.height());
  std::vector<Hit> hits;  // the person's nearest solid per roi pixel
  if (roi.area() > 0) {
    hits.resize(static_cast<std::size_t>(roi.area()));
    auto trace = [&](const cv::Rect& r, auto&& intersect, int material) {
      for (int y = r.y; y < r.y + r.height; ++y) {
        for (int x = r.x; x < r.x + r.width; ++x) {
          const Vec3 d =
              rays_[static_cast<std::size_t>(y) * w + x].cast<double>();
          double t;
          Vec3 n;
          if (!intersect(d, &t, &n)) continue;
          Hit& hit = hits[static_cast<std::size_t>(y - roi.y) * roi.width +
                          (x - roi.x)];
          if (t < hit.t) hit = {t, n, material};
        }
      }
    };
    for (std::size_t k = 0; k < ellipsoids.size(); ++k) {
      const Ellipsoid& e = ellipsoids[k];
      trace(
          rects_e[k],
          [&](const Vec3& d, double* t, Vec3* n) {
            return IntersectEllipsoid(e, o, d, t, n);
          },
          e.material);
    }
    for (std::size_t k = 0; k < capsules.size(); ++k) {
      const Capsule& c = capsules[k];
      trace(
          rects_c[k],
          [&](const Vec3& d, double* t, Vec3* n) {
            return IntersectCapsule(c, o, d, t, n);
          },
          c.material);
    }
    const cv::Vec3f albedo[kNumMaterials] = {look.shirt, look.trousers,
                                             look.skin, look.hair, look.shoes};
    cv::Mat colour(roi.size(), CV_32FC3, cv::Scalar::all(0)),
        cover(roi.size(), CV_32F, cv::Scalar(0));
    for (int y = 0; y < roi.height; ++y) {
      for (int x = 0; x < roi.width; ++x) {
        const Hit& hit = hits[static_cast<std::size_t>(y) * roi.width + x];
        if (hit.material < 0) continue;
        const Vec3 d =
            rays_[static_cast<std::size_t>(y + roi.y) * w + (x + roi.x)]
                .cast<double>();
        const Vec3 p = o + hit.t * d;
        const double diffuse = std::max(0.0, hit.normal.dot(light));
        const double fill = 0.5 + 0.5 * hit.normal.z();
        const double fabric =
            0.93 + 0.14 * ValueNoise3(p / 35.0, 99 + hit.material);
        const float k =
            static_cast<float>((0.5 + 0.45 * diffuse + 0.1 * fill) * fabric);
        colour.at<cv::Vec3f>(y, x) = albedo[hit.material] * k;
        cover.at<float>(y, x) = 1.0f;
      }
    }
    // Soften the silhouette edge as a lens would: blur coverage and
    // premultiplied colour.
    cv::Mat soft_colour, soft_cover;
    cv::GaussianBlur(colour, soft_colour, cv::Size(3, 3), 0.6);
    cv::GaussianBlur(cover, soft_cover, cv::Size(3, 3), 0.6);
    cv::Mat region = frame(roi);
    for (int y = 0; y < roi.height; ++y) {
      cv::Vec3b* out = region.ptr<cv::Vec3b>(y);
      const cv::Vec3f* c = soft_colour.ptr<cv::Vec3f>(y);
      const float* a = soft_cover.ptr<float>(y);
      for (int x = 0; x < roi.width; ++x) {
        if (a[x] <= 1e-3f) continue;
        for (int ch = 0; ch < 3; ++ch) {
          const float fg = c[x][ch] / a[x];
          out[x][ch] =
              cv::saturate_cast<uint8_t>(out[x][ch] * (1 - a[x]) + fg * a[x]);
        }
      }
    }
  }
  if (occluder != nullptr) DrawPanel(*occluder, roi, hits, &frame);
  AddNoise(&frame, rng);
  return frame;
}

}  // namespace posestream::core
