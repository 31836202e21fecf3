// Procedural furnished room: layout of walls, furniture, wall hangings and lights; exact ray casting.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "vinav/sensors/field_check.h"
#include "vinav/sensors/sim/scene.h"

namespace vinav::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 srgb_to_linear(const Vec3& c) {
  return Vec3(std::pow(c.x(), 2.2), std::pow(c.y(), 2.2), std::pow(c.z(), 2.2));
}

Vec3 hsv(double h_deg, double s, double v) {
  const double h = std::fmod(std::fmod(h_deg, 360.0) + 360.0, 360.0) / 60.0;
  const double c = v * s, x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0)), m = v - c;
  Vec3 rgb;
  if (h < 1) rgb = {c, x, 0};
  else if (h < 2) rgb = {x, c, 0};
  else if (h < 3) rgb = {0, c, x};
  else if (h < 4) rgb = {0, x, c};
  else if (h < 5) rgb = {x, 0, c};
  else rgb = {c, 0, x};
  return srgb_to_linear(rgb + Vec3::Constant(m));
}

class Layout {
 public:
  Layout(const std::vector<Eigen::Vector2d>& path, const RoomSceneOptions& o) : path_(path), opt_(o), rng_(o.seed) {}

  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  bool chance(double p) { return uni(0, 1) < p; }
  std::uint32_t seed32() { return static_cast<std::uint32_t>(rng_()); }
  Vec3 muted() { return hsv(uni(0, 360), uni(0.15, 0.45), uni(0.3, 0.75)); }
  Vec3 wood() {
    static const double hues[] = {25, 30, 35, 20};
    return hsv(hues[pick(4)] + uni(-4, 4), uni(0.35, 0.6), uni(0.35, 0.75));
  }

  int add_material(RoomScene* s, TextureKind kind, const Vec3& a, const Vec3& b, const Vec3& c) {
    Material m;
    m.kind = kind;
    m.a = a;
    m.b = b;
    m.c = c;
    m.seed = seed32();
    s->materials.push_back(m);
    return static_cast<int>(s->materials.size()) - 1;
  }

  // Distance from a path sample to the box footprint; true when every sample is at least the clearance away.
  bool clear_of_path(const Vec3& centre, const Eigen::Vector2d& heading, const Vec3& half) const {
    for (const auto& q : path_) {
      const Eigen::Vector2d d = q - centre.head<2>();
      const double lx = heading.x() * d.x() + heading.y() * d.y();
      const double ly = -heading.y() * d.x() + heading.x() * d.y();
      const double ex = std::max(0.0, std::abs(lx) - half.x()), ey = std::max(0.0, std::abs(ly) - half.y());
      if (std::hypot(ex, ey) < opt_.path_clearance_m) return false;
    }
    return true;
  }

  // Coarse overlap test of footprints (bounding circles), for free-standing furniture.
  bool overlaps(const RoomScene& s, const Vec3& centre, const Vec3& half) const {
    const double r = std::hypot(half.x(), half.y());
    for (const auto& b : s.boxes) {
      if (b.centre.z() - b.half.z() > 2.0 * half.z() + centre.z()) continue;
      if ((b.centre.head<2>() - centre.head<2>()).norm() < r + std::hypot(b.half.x(), b.half.y()) + 0.1) return true;
    }
    return false;
  }

  void add_box(RoomScene* s, const Vec3& c, const Eigen::Vector2d& heading, const Vec3& half, int mat,
               const std::string& label) {
    SceneBox b;
    b.centre = c;
    b.heading = heading.normalized();
    b.half = half;
    b.material = mat;
    b.label = label;
    s->boxes.push_back(b);
  }

  const std::vector<Eigen::Vector2d>& path_;
  RoomSceneOptions opt_;
  std::mt19937_64 rng_;
};

}  // namespace

bool RoomSceneOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("margin_m", margin_m, Bounds::closed_open(0.8, 50))
      .number("min_size_m", min_size_m, Bounds::closed_open(2, 200))
      .number("height_m", height_m, Bounds::closed_open(2.0, 10))
      .rule("path_clearance_m", path_clearance_m >= 0.2 && path_clearance_m < margin_m,
            "must be in [0.2, margin_m)")
      .integer("interior_items", interior_items, 0, 200)
      .ok();
}

RoomScene make_room_scene(const std::vector<Eigen::Vector2d>& path, const RoomSceneOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("room scene options: " + why);
  if (path.empty()) throw std::invalid_argument("room scene: the path has no samples");
  Layout L(path, options);
  RoomScene s;
  Eigen::Vector2d lo = path.front(), hi = path.front();
  for (const auto& p : path) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo -= Eigen::Vector2d::Constant(options.margin_m);
  hi += Eigen::Vector2d::Constant(options.margin_m);
  for (int a = 0; a < 2; ++a) {
    const double grow = std::max(0.0, options.min_size_m - (hi[a] - lo[a]));
    lo[a] -= 0.5 * grow;
    hi[a] += 0.5 * grow;
  }
  s.min = Vec3(lo.x(), lo.y(), 0.0);
  s.max = Vec3(hi.x(), hi.y(), options.height_m);

  // Shell materials.
  const Vec3 skirting = L.chance(0.5) ? hsv(40, 0.05, 0.9) : L.wood();
  const double wall_hue = L.chance(0.5) ? L.uni(25, 60) : L.uni(170, 230);
  for (int w = 0; w < 4; ++w) {
    const double hue = L.chance(0.3) ? L.uni(0, 360) : wall_hue + L.uni(-8, 8);
    s.wall_material[w] = L.add_material(&s, TextureKind::Plaster, hsv(hue, L.uni(0.04, 0.14), L.uni(0.62, 0.82)),
                                        skirting, Vec3::Zero());
  }
  if (L.chance(0.6)) {
    const Vec3 w1 = L.wood();
    s.floor_material = L.add_material(&s, TextureKind::WoodFloor, w1, 0.6 * w1, Vec3::Zero());
  } else {
    s.floor_material = L.add_material(&s, TextureKind::Carpet, hsv(L.uni(0, 360), L.uni(0.1, 0.3), L.uni(0.25, 0.45)),
                                      hsv(L.uni(0, 360), 0.2, 0.6), Vec3::Zero());
  }
  s.ceiling_material = L.add_material(&s, TextureKind::CeilingTiles, hsv(45, 0.04, 0.86), hsv(40, 0.05, 0.7),
                                      Vec3::Zero());

  // Lights: a grid of panels, about one per 2.6 m x 2.6 m.
  const int light_mat = L.add_material(&s, TextureKind::LightPanel, Vec3(2.2, 2.15, 2.0), Vec3::Zero(), Vec3::Zero());
  const double room_x = s.max.x() - s.min.x(), room_y = s.max.y() - s.min.y();
  const int nx = std::max(1, static_cast<int>(std::round(room_x / 2.6)));
  const int ny = std::max(1, static_cast<int>(std::round(room_y / 2.6)));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const Vec3 c(s.min.x() + (i + 0.5) * room_x / nx, s.min.y() + (j + 0.5) * room_y / ny, s.max.z() - 0.012);
      L.add_box(&s, c, Eigen::Vector2d(1, 0), Vec3(0.3, 0.3, 0.012), light_mat, "ceiling light");
      PointLight light;
      light.position = c - Vec3(0, 0, 0.1);
      light.power = 3.2;
      s.lights.push_back(light);
    }

  // Along each wall: furniture with things hung above, doors, paintings, posters.
  const Eigen::Vector2d inward[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (int w = 0; w < 4; ++w) {
    const bool along_y = (w < 2);
    const double len = along_y ? room_y : room_x;
    const Eigen::Vector2d n = inward[w];
    const Eigen::Vector2d t = along_y ? Eigen::Vector2d(0, 1) : Eigen::Vector2d(1, 0);
    const Eigen::Vector2d origin = (w == 0)   ? Eigen::Vector2d(s.min.x(), s.min.y())
                                   : (w == 1) ? Eigen::Vector2d(s.max.x(), s.min.y())
                                   : (w == 2) ? Eigen::Vector2d(s.min.x(), s.min.y())
                                              : Eigen::Vector2d(s.min.x(), s.max.y());
    auto at = [&](double u, double off, double z) {
      const Eigen::Vector2d q = origin + u * t + off * n;
      return Vec3(q.x(), q.y(), z);
    };
    auto hang = [&](double u_mid, double width, double z_mid, double height, TextureKind kind, const char* label) {
      Vec3 a = L.muted(), b = L.muted(), c = L.muted();
      if (kind == TextureKind::Poster) a = hsv(L.uni(0, 360), L.uni(0.3, 0.55), L.uni(0.35, 0.6));
      const int m = L.add_material(&s, kind, a, b, c);
      const double thick = (kind == TextureKind::Poster) ? 0.003 : 0.018;
      L.add_box(&s, at(u_mid, thick, z_mid), n, Vec3(thick, 0.5 * width, 0.5 * height), m, label);
    };
    double u = 0.9;
    while (u < len - 0.9) {
      const int kind = L.pick(8);
      if (kind == 0 || kind == 1) {  // bookshelf
        const double width = L.uni(0.7, 1.1), depth = 0.34, height = L.uni(1.6, 2.1);
        if (u + width > len - 0.9) break;
        const Vec3 half(0.5 * depth, 0.5 * width, 0.5 * height);
        const Vec3 c = at(u + 0.5 * width, 0.5 * depth + 0.01, 0.5 * height);
        if (L.clear_of_path(c, n, half)) {
          const Vec3 case_col = L.wood();
          L.add_box(&s, c, n, half, L.add_material(&s, TextureKind::Bookshelf, case_col, 0.6 * case_col, Vec3::Zero()),
                    "bookshelf");
        }
        u += width + L.uni(0.05, 0.4);
      } else if (kind == 2) {  // desk, monitor, and a painting above
        const double width = L.uni(1.1, 1.6), depth = 0.7, top = 0.74;
        if (u + width > len - 0.9) break;
        const Vec3 c_top = at(u + 0.5 * width, 0.5 * depth + 0.01, top - 0.015);
        const Vec3 half_top(0.5 * depth, 0.5 * width, 0.015);
        if (L.clear_of_path(c_top, n, half_top)) {
          const Vec3 wc = L.wood();
          const int wm = L.add_material(&s, TextureKind::Wood, wc, 0.7 * wc, Vec3::Zero());
          L.add_box(&s, c_top, n, half_top, wm, "desk top");
          for (int k = 0; k < 4; ++k) {
            const double du = (k % 2 ? 1 : -1) * (0.5 * width - 0.04), dn = (k / 2 ? 1 : -1) * (0.5 * depth - 0.04);
            L.add_box(&s, at(u + 0.5 * width + du, 0.5 * depth + 0.01 + dn, 0.5 * (top - 0.03)), n,
                      Vec3(0.02, 0.02, 0.5 * (top - 0.03)), wm, "desk leg");
          }
          const int mm = L.add_material(&s, TextureKind::Screen, Vec3(0.03, 0.03, 0.035), Vec3::Zero(), Vec3::Zero());
          const double mu = u + 0.5 * width + L.uni(-0.2, 0.2);
          L.add_box(&s, at(mu, 0.25, top + 0.26), n, Vec3(0.02, 0.28, 0.18), mm, "monitor");
          L.add_box(&s, at(mu, 0.22, top + 0.04), n, Vec3(0.08, 0.1, 0.04), mm, "monitor stand");
          if (L.chance(0.7)) {
            const int fm = L.add_material(&s, TextureKind::Fabric, L.muted(), Vec3::Zero(), Vec3::Zero());
            const Vec3 seat = at(u + 0.5 * width + L.uni(-0.3, 0.3), depth + 0.15, 0.45);
            if (L.clear_of_path(seat, n, Vec3(0.24, 0.24, 0.05))) {
              L.add_box(&s, seat, n, Vec3(0.23, 0.23, 0.05), fm, "chair seat");
              L.add_box(&s, seat + Vec3(n.x(), n.y(), 0) * 0.21 + Vec3(0, 0, 0.3), n, Vec3(0.03, 0.22, 0.25), fm,
                        "chair back");
              L.add_box(&s, seat - Vec3(0, 0, 0.22), n, Vec3(0.03, 0.03, 0.2), fm, "chair post");
            }
          }
          hang(u + 0.5 * width, L.uni(0.6, 1.1), L.uni(1.55, 1.75), L.uni(0.45, 0.75), TextureKind::Painting,
               "painting");
        }
        u += width + L.uni(0.1, 0.5);
      } else if (kind == 3) {  // metal cabinet with a poster above
        const double width = L.uni(0.5, 0.9), depth = 0.45, height = L.uni(0.7, 1.3);
        if (u + width > len - 0.9) break;
        const Vec3 half(0.5 * depth, 0.5 * width, 0.5 * height);
        const Vec3 c = at(u + 0.5 * width, 0.5 * depth + 0.01, 0.5 * height);
        if (L.clear_of_path(c, n, half)) {
          L.add_box(&s, c, n, half,
                    L.add_material(&s, TextureKind::Metal, hsv(L.uni(180, 230), L.uni(0.03, 0.15), L.uni(0.45, 0.7)),
                                   Vec3::Zero(), Vec3::Zero()),
                    "cabinet");
          hang(u + 0.5 * width, 0.5, height + 0.55, 0.7, TextureKind::Poster, "poster");
        }
        u += width + L.uni(0.1, 0.5);
      } else if (kind == 4) {  // door
        const double width = 0.9;
        if (u + width > len - 0.9) break;
        const Vec3 dc = L.chance(0.5) ? L.wood() : hsv(L.uni(0, 360), L.uni(0.05, 0.25), L.uni(0.4, 0.8));
        L.add_box(&s, at(u + 0.5 * width, 0.02, 1.025), n, Vec3(0.02, 0.5 * width, 1.025),
                  L.add_material(&s, TextureKind::Door, dc, Vec3::Zero(), Vec3::Zero()), "door");
        u += width + L.uni(0.3, 0.8);
      } else if (kind == 5 || kind == 6) {  // painting or poster alone
        const double width = L.uni(0.5, 1.2);
        if (u + width > len - 0.9) break;
        if (L.chance(0.5))
          hang(u + 0.5 * width, width, L.uni(1.3, 1.6), L.uni(0.4, 0.9), TextureKind::Painting, "painting");
        else
          hang(u + 0.5 * width, std::min(width, 0.7), 1.45, 0.9, TextureKind::Poster, "poster");
        u += width + L.uni(0.2, 0.6);
      } else {
        u += L.uni(0.2, 0.6);  // bare wall
      }
    }
  }

  // Free-standing furniture inside the room, away from the path.
  for (int k = 0; k < options.interior_items; ++k) {
    for (int attempt = 0; attempt < 30; ++attempt) {
      const double yaw = L.uni(-kPi, kPi);
      const Eigen::Vector2d h(std::cos(yaw), std::sin(yaw));
      const int type = L.pick(3);
      Vec3 half = type == 0 ? Vec3(0.4, 0.6, 0.37) : type == 1 ? Vec3(0.25, 0.35, 0.5) : Vec3(0.45, 0.9, 0.22);
      const Vec3 c(L.uni(s.min.x() + 0.6, s.max.x() - 0.6), L.uni(s.min.y() + 0.6, s.max.y() - 0.6), half.z());
      if (!L.clear_of_path(c, h, half) || L.overlaps(s, c, half)) continue;
      if (type == 0) {  // table
        const Vec3 wc = L.wood();
        const int wm = L.add_material(&s, TextureKind::Wood, wc, 0.7 * wc, Vec3::Zero());
        L.add_box(&s, Vec3(c.x(), c.y(), 0.725), h, Vec3(half.x(), half.y(), 0.02), wm, "table top");
        for (int q = 0; q < 4; ++q) {
          const double lx = (q % 2 ? 1 : -1) * (half.x() - 0.05), ly = (q / 2 ? 1 : -1) * (half.y() - 0.05);
          const Vec3 lc(c.x() + h.x() * lx - h.y() * ly, c.y() + h.y() * lx + h.x() * ly, 0.355);
          L.add_box(&s, lc, h, Vec3(0.025, 0.025, 0.355), wm, "table leg");
        }
      } else if (type == 1) {  // cabinet
        L.add_box(&s, c, h, half,
                  L.add_material(&s, TextureKind::Metal, hsv(L.uni(0, 360), L.uni(0.05, 0.3), L.uni(0.4, 0.7)),
                                 Vec3::Zero(), Vec3::Zero()),
                  "cabinet");
      } else {  // sofa: seat and back
        const int fm = L.add_material(&s, TextureKind::Fabric, L.muted(), Vec3::Zero(), Vec3::Zero());
        L.add_box(&s, c, h, half, fm, "sofa seat");
        const Vec3 back(c.x() - h.x() * (half.x() - 0.1), c.y() - h.y() * (half.x() - 0.1), 0.62);
        L.add_box(&s, back, h, Vec3(0.1, half.y(), 0.2), fm, "sofa back");
      }
      break;
    }
  }
  return s;
}

bool intersect_scene(const RoomScene& scene, const Vec3& o, const Vec3& d, SurfaceHit* hit,
                     const std::vector<int>* candidates) {
  constexpr double kEps = 1e-9;
  double best = std::numeric_limits<double>::infinity();
  int best_axis = -1, best_box = -1;
  bool best_pos = false;
  // Room shell, seen from inside: the nearest exit plane.
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) continue;
    const double bound = d[a] > 0 ? scene.max[a] : scene.min[a];
    const double t = (bound - o[a]) / d[a];
    if (t > kEps && t < best) {
      best = t;
      best_axis = a;
      best_pos = d[a] > 0;
    }
  }
  // Boxes (slab test in the box frame).
  Vec3 best_local = Vec3::Zero();
  const int n_boxes = candidates ? static_cast<int>(candidates->size()) : static_cast<int>(scene.boxes.size());
  for (int k = 0; k < n_boxes; ++k) {
    const int bi = candidates ? (*candidates)[k] : k;
    const SceneBox& b = scene.boxes[bi];
    const Vec3 r = o - b.centre;
    const double cs = b.heading.x(), sn = b.heading.y();
    const Vec3 lo(cs * r.x() + sn * r.y(), -sn * r.x() + cs * r.y(), r.z());
    const Vec3 ld(cs * d.x() + sn * d.y(), -sn * d.x() + cs * d.y(), d.z());
    double tmin = -std::numeric_limits<double>::infinity(), tmax = std::numeric_limits<double>::infinity();
    int axis = -1;
    bool inside = true;
    for (int a = 0; a < 3 && inside; ++a) {
      if (std::abs(ld[a]) < 1e-300) {
        if (std::abs(lo[a]) > b.half[a]) inside = false;
        continue;
      }
      double t1 = (-b.half[a] - lo[a]) / ld[a], t2 = (b.half[a] - lo[a]) / ld[a];
      if (t1 > t2) std::swap(t1, t2);
      if (t1 > tmin) {
        tmin = t1;
        axis = a;
      }
      tmax = std::min(tmax, t2);
      if (tmin > tmax) inside = false;
    }
    if (!inside || axis < 0 || tmin <= kEps || tmin >= best) continue;
    best = tmin;
    best_box = bi;
    best_axis = axis;
    best_local = lo + tmin * ld;
  }
  if (best_axis < 0 || !std::isfinite(best)) return false;
  if (!hit) return true;
  hit->t = best;
  hit->point = o + best * d;
  hit->box = best_box;
  if (best_box < 0) {
    hit->face_axis = best_axis == 2 ? 2 : (best_axis == 0 ? 0 : 1);
    hit->front = false;
    hit->normal = Vec3::Zero();
    hit->normal[best_axis] = best_pos ? -1.0 : 1.0;
    const Vec3 rel = hit->point - scene.min;
    if (best_axis == 2) {
      hit->material = best_pos ? scene.ceiling_material : scene.floor_material;
      hit->uv = Eigen::Vector2d(rel.x(), rel.y());
      hit->size = Eigen::Vector2d(scene.max.x() - scene.min.x(), scene.max.y() - scene.min.y());
    } else if (best_axis == 0) {
      hit->material = scene.wall_material[best_pos ? 1 : 0];
      hit->uv = Eigen::Vector2d(rel.y(), rel.z());
      hit->size = Eigen::Vector2d(scene.max.y() - scene.min.y(), scene.max.z());
    } else {
      hit->material = scene.wall_material[best_pos ? 3 : 2];
      hit->uv = Eigen::Vector2d(rel.x(), rel.z());
      hit->size = Eigen::Vector2d(scene.max.x() - scene.min.x(), scene.max.z());
    }
    return true;
  }
  const SceneBox& b = scene.boxes[best_box];
  hit->material = b.material;
  hit->face_axis = best_axis;
  const double sgn = best_local[best_axis] > 0 ? 1.0 : -1.0;
  hit->front = (best_axis == 0 && sgn > 0);
  Vec3 ln = Vec3::Zero();
  ln[best_axis] = sgn;
  const double cs = b.heading.x(), sn = b.heading.y();
  hit->normal = Vec3(cs * ln.x() - sn * ln.y(), sn * ln.x() + cs * ln.y(), ln.z());
  const Vec3 q = best_local + b.half;  // from the box corner
  if (best_axis == 0) {
    hit->uv = Eigen::Vector2d(q.y(), q.z());
    hit->size = Eigen::Vector2d(2 * b.half.y(), 2 * b.half.z());
  } else if (best_axis == 1) {
    hit->uv = Eigen::Vector2d(q.x(), q.z());
    hit->size = Eigen::Vector2d(2 * b.half.x(), 2 * b.half.z());
  } else {
    hit->uv = Eigen::Vector2d(q.x(), q.y());
    hit->size = Eigen::Vector2d(2 * b.half.x(), 2 * b.half.y());
  }
  return true;
}

}  // namespace vinav::sim
