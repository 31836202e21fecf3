// Ray-cast RGB-D rendering of the simulated room and the Kinect v1 depth model.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "vinav/sensors/field_check.h"
#include "vinav/sensors/pixel_rays.h"
#include "vinav/sensors/sim/renderer.h"

namespace vinav::sim {
namespace {

inline std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
inline double uniform_of(std::uint64_t h) { return (static_cast<double>(h >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
// A standard normal draw that depends only on (seed, index): deterministic under any thread schedule.
inline double gauss(std::uint64_t seed, std::uint64_t index) {
  const std::uint64_t h1 = splitmix(seed ^ splitmix(index)), h2 = splitmix(h1);
  return std::sqrt(-2.0 * std::log(uniform_of(h1))) * std::cos(6.283185307179586 * uniform_of(h2));
}

// A cheap near-Gaussian draw (Irwin-Hall: sum of four 16-bit uniforms, scaled to unit variance) for image noise.
inline double gauss_fast(std::uint64_t seed, std::uint64_t index) {
  const std::uint64_t h = splitmix(seed ^ (index * 0x9E3779B97F4A7C15ull));
  const double s = static_cast<double>((h & 0xFFFF) + ((h >> 16) & 0xFFFF) + ((h >> 32) & 0xFFFF) + (h >> 48));
  return (s / 65536.0 - 2.0) * 1.7320508075688772;  // var of a sum of 4 U(0,1) = 1/3
}

struct BoxBounds {
  bool always = false;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // normalised image coordinates (x/z, y/z)
};

}  // namespace

bool RenderOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("exposure", exposure, Bounds::open(0, 100))
      .number("vignetting", vignetting, Bounds::closed_open(0, 1))
      .number("blur_sigma_px", blur_sigma_px, Bounds::closed_open(0, 10))
      .number("colour_noise_dn", colour_noise_dn, Bounds::closed_open(0, 50))
      .number("shot_noise", shot_noise, Bounds::closed_open(0, 10))
      .number("disparity_step", disparity_step, Bounds::closed_open(0, 0.1), "1/m")
      .number("edge_jump_rel", edge_jump_rel, Bounds::open(0, 1))
      .number("projector_baseline_m", projector_baseline_m, Bounds::closed_open(0, 1))
      .number("grazing_cos_min", grazing_cos_min, Bounds::closed_open(0, 1))
      .number("dropout", dropout, Bounds::closed_open(0, 1))
      .number("frame_disparity_offset_sigma", frame_disparity_offset_sigma, Bounds::closed_open(0, 0.1), "1/m")
      .number("frame_disparity_tilt_x_sigma", frame_disparity_tilt_x_sigma, Bounds::closed_open(0, 0.1), "1/m")
      .number("frame_disparity_tilt_y_sigma", frame_disparity_tilt_y_sigma, Bounds::closed_open(0, 0.1), "1/m")
      .ok();
}

Renderer::Renderer(const RoomScene& scene, const CameraModel& camera, const RenderOptions& options)
    : scene_(scene), camera_(camera), options_(options) {
  std::string why;
  if (!camera.IsValid(&why)) throw std::invalid_argument("camera model: " + why);
  if (!options.IsValid(&why)) throw std::invalid_argument("render options: " + why);
  rays_ = undistorted_pixel_rays(camera);
}

RenderedFrame Renderer::Render(const Pose& T_w_c, std::uint64_t frame_seed, const Lighting& lighting) const {
  const int W = camera_.width, H = camera_.height;
  const Mat3 R_w_c = T_w_c.q.toRotationMatrix();
  const Vec3 o = T_w_c.p;
  const Pose T_c_w = T_w_c.inverse();

  // Screen-space bounds of every box, so a pixel tests only the boxes that can cover it.
  std::vector<BoxBounds> bounds(scene_.boxes.size());
  for (size_t i = 0; i < scene_.boxes.size(); ++i) {
    const SceneBox& b = scene_.boxes[i];
    BoxBounds& bb = bounds[i];
    bb.x0 = bb.y0 = 1e300;
    bb.x1 = bb.y1 = -1e300;
    for (int k = 0; k < 8; ++k) {
      const Vec3 l((k & 1 ? 1 : -1) * b.half.x(), (k & 2 ? 1 : -1) * b.half.y(), (k & 4 ? 1 : -1) * b.half.z());
      const Vec3 w(b.centre.x() + b.heading.x() * l.x() - b.heading.y() * l.y(),
                   b.centre.y() + b.heading.y() * l.x() + b.heading.x() * l.y(), b.centre.z() + l.z());
      const Vec3 c = T_c_w * w;
      if (c.z() < 1e-3) {
        bb.always = true;
        break;
      }
      bb.x0 = std::min(bb.x0, c.x() / c.z());
      bb.x1 = std::max(bb.x1, c.x() / c.z());
      bb.y0 = std::min(bb.y0, c.y() / c.z());
      bb.y1 = std::max(bb.y1, c.y() / c.z());
    }
    if (!bb.always && (bb.x0 > 3.0 || bb.x1 < -3.0 || bb.y0 > 3.0 || bb.y1 < -3.0)) bb.x0 = 1e300;  // off screen
  }
  std::vector<double> light_scale(scene_.lights.size(), 1.0);
  for (size_t i = 0; i < light_scale.size() && i < lighting.light_scale.size(); ++i) light_scale[i] = lighting.light_scale[i];

  cv::Mat radiance(H, W, CV_32FC3), depth(H, W, CV_32FC1), cosi(H, W, CV_32FC1);
  tbb::parallel_for(tbb::blocked_range<int>(0, H, 8), [&](const tbb::blocked_range<int>& rows) {
    std::vector<int> row_boxes, pixel_boxes;
    row_boxes.reserve(scene_.boxes.size());
    pixel_boxes.reserve(scene_.boxes.size());
    for (int v = rows.begin(); v < rows.end(); ++v) {
      double ry0 = 1e300, ry1 = -1e300;
      for (int u = 0; u < W; ++u) {
        ry0 = std::min(ry0, rays_[static_cast<size_t>(v) * W + u].y());
        ry1 = std::max(ry1, rays_[static_cast<size_t>(v) * W + u].y());
      }
      row_boxes.clear();
      for (size_t i = 0; i < bounds.size(); ++i)
        if (bounds[i].always || (bounds[i].y0 <= ry1 + 1e-9 && bounds[i].y1 >= ry0 - 1e-9)) row_boxes.push_back(static_cast<int>(i));
      auto* rad_row = radiance.ptr<cv::Vec3f>(v);
      auto* z_row = depth.ptr<float>(v);
      auto* c_row = cosi.ptr<float>(v);
      for (int u = 0; u < W; ++u) {
        const Eigen::Vector2d& r = rays_[static_cast<size_t>(v) * W + u];
        pixel_boxes.clear();
        for (int i : row_boxes) {
          const BoxBounds& bb = bounds[i];
          if (bb.always || (r.x() >= bb.x0 - 1e-9 && r.x() <= bb.x1 + 1e-9 && r.y() >= bb.y0 - 1e-9 && r.y() <= bb.y1 + 1e-9))
            pixel_boxes.push_back(i);
        }
        const Vec3 dc(r.x(), r.y(), 1.0);
        const Vec3 dw = R_w_c * dc;
        SurfaceHit hit;
        if (!intersect_scene(scene_, o, dw, &hit, &pixel_boxes)) {
          rad_row[u] = cv::Vec3f(0, 0, 0);
          z_row[u] = 0.f;
          c_row[u] = 0.f;
          continue;
        }
        const double len = dc.norm();
        const double cos_inc = std::abs(hit.normal.dot(dw)) / len;
        const double fp = hit.t * len / (camera_.fx * std::max(cos_inc, 0.15));
        bool emissive = false;
        const Vec3 albedo = surface_albedo(scene_, hit, fp, &emissive);
        Vec3 L;
        if (emissive) {
          L = albedo;
        } else {
          double E = scene_.ambient;
          for (size_t li = 0; li < scene_.lights.size(); ++li) {
            const Vec3 d = scene_.lights[li].position - hit.point;
            const double d2 = d.squaredNorm();
            const double c = hit.normal.dot(d) / std::sqrt(d2);
            if (c > 0) E += light_scale[li] * scene_.lights[li].power * c / d2;
          }
          L = albedo * E;
        }
        L = L.cwiseProduct(lighting.tint) * (lighting.gain * options_.exposure);
        rad_row[u] = cv::Vec3f(static_cast<float>(L.z()), static_cast<float>(L.y()), static_cast<float>(L.x()));  // BGR
        z_row[u] = static_cast<float>(hit.t);  // dc has z = 1, so t is the depth z
        c_row[u] = static_cast<float>(cos_inc);
      }
    }
  });

  if (options_.blur_sigma_px > 0) cv::GaussianBlur(radiance, radiance, cv::Size(0, 0), options_.blur_sigma_px);

  RenderedFrame out;
  out.bgr.create(H, W, CV_8UC3);
  const double r_max2 = std::pow(std::max(camera_.cx, W - camera_.cx) / camera_.fx, 2) +
                        std::pow(std::max(camera_.cy, H - camera_.cy) / camera_.fy, 2);
  const std::uint64_t colour_seed = splitmix(frame_seed ^ 0xC0105EEDull);
  // Gamma (1/2.2) through a table over linear values 0..4 in 1/1024 steps (linear interpolation between entries).
  static const std::vector<double> gamma_lut = [] {
    std::vector<double> t(4097);
    for (int i = 0; i <= 4096; ++i) t[i] = 255.0 * std::pow(i / 1024.0, 1.0 / 2.2);
    return t;
  }();
  const double read_var = options_.colour_noise_dn * options_.colour_noise_dn;
  const double shot_var = options_.shot_noise * options_.shot_noise;
  tbb::parallel_for(tbb::blocked_range<int>(0, H, 16), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v) {
      const auto* rad_row = radiance.ptr<cv::Vec3f>(v);
      auto* px = out.bgr.ptr<cv::Vec3b>(v);
      for (int u = 0; u < W; ++u) {
        const Eigen::Vector2d& r = rays_[static_cast<size_t>(v) * W + u];
        const double vig = 1.0 - options_.vignetting * std::min(1.0, r.squaredNorm() / r_max2);
        for (int ch = 0; ch < 3; ++ch) {
          const double lin = std::max(0.0, static_cast<double>(rad_row[u][ch]) * vig);
          const double x = std::min(lin, 4.0) * 1024.0;
          const int i0 = std::min(4095, static_cast<int>(x));
          double dn = gamma_lut[i0] + (x - i0) * (gamma_lut[i0 + 1] - gamma_lut[i0]);
          const std::uint64_t idx = (static_cast<std::uint64_t>(v) * W + u) * 3 + ch;
          if (options_.colour_noise_dn > 0 || options_.shot_noise > 0) {
            const double sigma = std::sqrt(read_var + shot_var * std::min(dn, 255.0));
            dn += sigma * gauss_fast(colour_seed, idx);
          }
          px[u][ch] = static_cast<unsigned char>(std::clamp(std::lround(dn), 0L, 255L));
        }
      }
    }
  });
  out.depth_true = depth;
  out.depth_u16 = kinect_depth(depth, cosi, camera_, options_, splitmix(frame_seed ^ 0xDE9711ull));
  return out;
}

cv::Mat kinect_depth(const cv::Mat& z_true, const cv::Mat& cosi, const CameraModel& camera, const RenderOptions& opt,
                     std::uint64_t seed) {
  if (z_true.type() != CV_32FC1) throw std::invalid_argument("kinect_depth: depth must be CV_32FC1");
  if (!cosi.empty() && (cosi.type() != CV_32FC1 || cosi.size() != z_true.size()))
    throw std::invalid_argument("kinect_depth: cos_incidence must be CV_32FC1 of the depth's size");
  const int W = z_true.cols, H = z_true.rows;
  cv::Mat out(H, W, CV_16UC1);
  const double fb = camera.fx * opt.projector_baseline_m;
  // The frame's disparity error (RenderOptions::frame_disparity_*): three draws of its own stream.
  const std::uint64_t field_seed = splitmix(seed ^ 0xF1E1DB1A5ull);
  const double b0 = opt.frame_disparity_offset_sigma * gauss(field_seed, 0);
  const double b1 = opt.frame_disparity_tilt_x_sigma * gauss(field_seed, 1);
  const double b2 = opt.frame_disparity_tilt_y_sigma * gauss(field_seed, 2);
  const bool field = b0 != 0 || b1 != 0 || b2 != 0;
  tbb::parallel_for(tbb::blocked_range<int>(0, H, 16), [&](const tbb::blocked_range<int>& rows) {
    std::vector<unsigned char> drop(W);
    for (int v = rows.begin(); v < rows.end(); ++v) {
      const float* zr = z_true.ptr<float>(v);
      std::fill(drop.begin(), drop.end(), 0);
      if (opt.depth_edges) {
        // The farther pixel of every large jump (mixed pixels), in all four directions.
        for (int u = 0; u < W; ++u) {
          const double z = zr[u];
          if (z <= 0) continue;
          auto nearer = [&](double zn) { return zn > 0 && zn < z * (1.0 - opt.edge_jump_rel); };
          if ((u > 0 && nearer(zr[u - 1])) || (u + 1 < W && nearer(zr[u + 1])) ||
              (v > 0 && nearer(z_true.ptr<float>(v - 1)[u])) || (v + 1 < H && nearer(z_true.ptr<float>(v + 1)[u])))
            drop[u] = 1;
        }
        // Projector shadow: the projector sits at +x, so background just left of a near object's left edge is
        // not lit; width fx·b·(1/z_near − 1/z_far) pixels.
        for (int u = 1; u < W; ++u) {
          const double zn = zr[u], zf = zr[u - 1];
          if (!(zn > 0 && zf > zn * (1.0 + opt.edge_jump_rel))) continue;
          const int width = static_cast<int>(std::lround(fb * (1.0 / zn - 1.0 / zf)));
          for (int k = 1; k <= width && u - k >= 0; ++k)
            if (zr[u - k] > zn) drop[u - k] = 1;
        }
      }
      const float* cr = cosi.empty() ? nullptr : cosi.ptr<float>(v);
      auto* o = out.ptr<std::uint16_t>(v);
      for (int u = 0; u < W; ++u) {
        double z = zr[u];
        const std::uint64_t idx = static_cast<std::uint64_t>(v) * W + u;
        if (z <= 0 || drop[u] || (cr && cr[u] < opt.grazing_cos_min) ||
            (opt.dropout > 0 && uniform_of(splitmix(seed ^ splitmix(idx ^ 0xD5011ull))) < opt.dropout)) {
          o[u] = 0;
          continue;
        }
        if (field) {
          const double w = 1.0 / z + b0 + b1 * (u - camera.cx) / camera.fx + b2 * (v - camera.cy) / camera.fy;
          z = w > 0 ? 1.0 / w : 0.0;
        }
        if (opt.depth_noise) z += camera.depth_sigma(z) * gauss(seed, idx);
        if (opt.disparity_step > 0 && z > 0) {
          const double w = std::round((1.0 / z) / opt.disparity_step) * opt.disparity_step;
          z = w > 0 ? 1.0 / w : 0.0;
        }
        if (!(z >= camera.depth_min && z <= camera.depth_max)) {
          o[u] = 0;
          continue;
        }
        o[u] = static_cast<std::uint16_t>(std::min(65535L, std::lround(z * camera.depth_scale)));
      }
    }
  });
  return out;
}

}  // namespace vinav::sim
