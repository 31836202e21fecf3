// Procedural textures of the simulated room: band-limited value-noise fBm and pattern generators.
#include <algorithm>
#include <cmath>

#include "vinav/sensors/sim/scene.h"

namespace vinav::sim {
namespace {


inline std::uint32_t hash2(std::int64_t x, std::int64_t y, std::uint32_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
                    (static_cast<std::uint64_t>(y) + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full ^
                    (static_cast<std::uint64_t>(seed) << 17);
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 32;
  return static_cast<std::uint32_t>(h);
}
inline double rand01(std::int64_t x, std::int64_t y, std::uint32_t seed) { return hash2(x, y, seed) * (1.0 / 4294967296.0); }
inline double lattice(std::int64_t x, std::int64_t y, std::uint32_t seed) { return 2.0 * rand01(x, y, seed) - 1.0; }
inline double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
inline double lerp(double a, double b, double t) { return a + (b - a) * t; }
inline double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}
inline Vec3 mix(const Vec3& a, const Vec3& b, double t) { return a + (b - a) * t; }

// Value noise in [-1, 1], unit lattice.
double value_noise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = fade(x - fx), ty = fade(y - fy);
  return lerp(lerp(lattice(ix, iy, seed), lattice(ix + 1, iy, seed), tx),
              lerp(lattice(ix, iy + 1, seed), lattice(ix + 1, iy + 1, seed), tx), ty);
}

// Weight of a pattern of wavelength lambda seen with pixel footprint fp: 1 when well resolved, 0 below 2 px.
inline double resolved(double lambda, double fp) { return std::clamp((lambda / fp - 2.0) * 0.5, 0.0, 1.0); }

// Band-limited fBm in [-1, 1] of metres (x, y) with the lowest frequency freq (cycles/m).
double fbm(double x, double y, std::uint32_t seed, int octaves, double freq, double fp, double gain = 0.5) {
  double sum = 0, norm = 0, amp = 1;
  for (int o = 0; o < octaves; ++o) {
    const double w = resolved(1.0 / freq, fp);
    if (w > 0) sum += amp * w * value_noise(x * freq + 17.3 * o, y * freq - 9.1 * o, seed + 101u * o);
    norm += amp;
    amp *= gain;
    freq *= 2.0;
  }
  return sum / norm;
}

// Stripes (sin) that fade to their mean when unresolved.
inline double stripes(double phase_cycles, double lambda, double fp) {
  return resolved(lambda, fp) * std::sin(kTwoPi * phase_cycles);
}

// Coverage of a thin line of width lw at signed distance d from its centre line, pixel footprint fp.
inline double line_cover(double d, double lw, double fp) {
  const double half = 0.5 * std::max(lw, fp);
  return std::abs(d) < half ? std::min(1.0, lw / fp) : 0.0;
}

Vec3 palette_colour(std::uint32_t seed, int k) {
  // Muted colour from a hash: hue anywhere, saturation 0.2-0.55, value 0.25-0.8 (then to linear).
  const double h = rand01(k, 1, seed) * 360.0, s = 0.2 + 0.35 * rand01(k, 2, seed), v = 0.25 + 0.55 * rand01(k, 3, seed);
  const double hh = h / 60.0, c = v * s, x = c * (1 - std::abs(std::fmod(hh, 2.0) - 1)), m = v - c;
  Vec3 rgb = hh < 1 ? Vec3(c, x, 0) : hh < 2 ? Vec3(x, c, 0) : hh < 3 ? Vec3(0, c, x) : hh < 4 ? Vec3(0, x, c)
           : hh < 5 ? Vec3(x, 0, c) : Vec3(c, 0, x);
  rgb += Vec3::Constant(m);
  return Vec3(std::pow(rgb.x(), 2.2), std::pow(rgb.y(), 2.2), std::pow(rgb.z(), 2.2));
}

// Wood grain along x: growth rings distorted by noise, plus fibres.
double wood_grain(double x, double y, std::uint32_t seed, double fp) {
  const double warp = fbm(x, y, seed, 3, 1.5, fp);
  const double ring = 0.5 + 0.5 * stripes(y * 55.0 + 4.0 * warp + 0.3 * value_noise(x * 3, y * 40, seed + 7), 1.0 / 55.0, fp);
  const double fibre = fbm(x * 0.05, y, seed + 3, 3, 300.0, fp * 1.0);
  return 0.55 * ring + 0.25 * fibre + 0.35 * warp;
}

// A "printed text" pattern: rows of words made of letter strokes; returns ink coverage 0..1.
double text_ink(double x, double y, std::uint32_t seed, double row_pitch, double fp) {
  const double row = std::floor(y / row_pitch), ry = y - row * row_pitch;
  const double x_height = 0.45 * row_pitch;
  if (ry > x_height) return 0.0;
  // Words: cells of 1 cm, a word ends where the hash says so.
  const double cell = 0.55 * row_pitch;
  const double cx = std::floor(x / cell);
  const auto ri = static_cast<std::int64_t>(row), ci = static_cast<std::int64_t>(cx);
  if (rand01(ri, 78, seed) < 0.12) return 0.0;  // blank line
  if (rand01(ri, ci, seed) < 0.18) return 0.0;  // space
  const double mean_ink = 0.35;
  const double w = resolved(cell * 0.25, fp);
  if (w <= 0) return mean_ink;
  const double letters = 0.5 + 0.5 * std::sin(kTwoPi * x / (cell * 0.25) + 6.0 * rand01(ri, ci, seed + 1));
  const double body = (letters > 0.45 ? 1.0 : 0.0) * (0.6 + 0.4 * value_noise(x * 900, y * 900, seed));
  return lerp(mean_ink, std::clamp(body, 0.0, 1.0), w);
}

Vec3 painting(const Material& m, double x, double y, double fp_rel) {
  // x, y in [0, 1] of the picture; fp_rel is the footprint in the same units.
  const std::uint32_t s = m.seed;
  if (m.seed % 2 == 0) {  // landscape
    const double horizon = 0.45 + 0.2 * rand01(1, 1, s) + 0.05 * fbm(x, 0, s, 3, 3, fp_rel);
    if (y > horizon) {  // sky (v grows upward)
      const double cloud = std::max(0.0, fbm(x * 1.6, y * 3.0, s + 5, 5, 2.0, fp_rel));
      return mix(mix(m.c, Vec3(0.7, 0.72, 0.75), (y - horizon) / (1.0 - horizon) * 0.5), Vec3(0.85, 0.85, 0.85), cloud);
    }
    const double hills = fbm(x * 2.0, y * 4.0, s + 9, 6, 2.0, fp_rel);
    const double detail = fbm(x, y, s + 11, 5, 30.0, fp_rel);
    return mix(m.a, m.b, std::clamp(0.5 + 0.8 * hills, 0.0, 1.0)) * (0.8 + 0.35 * detail);
  }
  // Abstract: domain-warped fBm through a three-colour palette, with a few soft discs.
  const double wx = fbm(x, y, s + 1, 4, 2.0, fp_rel), wy = fbm(x, y, s + 2, 4, 2.0, fp_rel);
  const double f = fbm(x + 0.6 * wx, y + 0.6 * wy, s + 3, 6, 3.0, fp_rel);
  Vec3 col = f < 0 ? mix(m.a, m.b, std::clamp(f + 1.0, 0.0, 1.0)) : mix(m.b, m.c, std::clamp(f * 1.5, 0.0, 1.0));
  for (int k = 0; k < 3; ++k) {
    const double px = rand01(k, 10, s), py = rand01(k, 11, s), r = 0.08 + 0.15 * rand01(k, 12, s);
    const double d = std::hypot(x - px, y - py);
    col = mix(col, palette_colour(s, k + 5), 0.8 * (1.0 - smoothstep(r * 0.9, r, d)));
  }
  return col * (0.9 + 0.2 * fbm(x, y, s + 4, 3, 40.0, fp_rel));
}

}  // namespace

Vec3 surface_albedo(const RoomScene& scene, const SurfaceHit& hit, double fp, bool* emissive) {
  const Material& m = scene.materials[hit.material];
  const double u = hit.uv.x(), v = hit.uv.y();
  const std::uint32_t s = m.seed;
  fp = std::max(fp, 1e-5);
  if (emissive) *emissive = false;
  switch (m.kind) {
    case TextureKind::Plaster: {
      if (v < 0.09) {  // skirting board with a top edge line
        const double edge = line_cover(v - 0.088, 0.004, fp);
        return m.b * (0.95 + 0.05 * fbm(u, v, s + 9, 3, 20, fp)) * (1.0 - 0.35 * edge);
      }
      const double low = fbm(u, v, s, 5, 0.6, fp, 0.55);
      const double fine = fbm(u, v, s + 2, 3, 60.0, fp);
      const double stain = std::max(0.0, low - 0.3);
      return m.a * (1.0 + 0.07 * low + 0.035 * fine - 0.3 * stain);
    }
    case TextureKind::WoodFloor: {
      const double W = 0.14, Lp = 1.2;
      const double row = std::floor(u / W);
      const auto ri = static_cast<std::int64_t>(row);
      const double vv = v + Lp * rand01(ri, 0, s);
      const double col = std::floor(vv / Lp);
      const auto ci = static_cast<std::int64_t>(col);
      const double lu = u - row * W, lv = vv - col * Lp;
      const double tint = rand01(ri, ci, s + 1);
      Vec3 base = mix(m.a, m.b, 0.6 * tint) * (0.85 + 0.3 * rand01(ri, ci, s + 2));
      const double g = wood_grain(lv, lu + 0.37 * ci, s + static_cast<std::uint32_t>(ri * 13 + ci), fp);
      base *= 0.72 + 0.5 * g;
      const double seam = std::max(line_cover(std::min(lu, W - lu), 0.002, fp), line_cover(std::min(lv, Lp - lv), 0.002, fp));
      return base * (1.0 - 0.55 * seam);
    }
    case TextureKind::Carpet: {
      const double T = 0.5;
      const auto ti = static_cast<std::int64_t>(std::floor(u / T)), tj = static_cast<std::int64_t>(std::floor(v / T));
      const double tile = 0.96 + 0.08 * rand01(ti, tj, s);
      const double speck = fbm(u, v, s + 1, 3, 150.0, fp);
      const double blotch = fbm(u, v, s + 2, 3, 1.5, fp);
      const double fleck_cell = 0.004;
      const double fw = resolved(fleck_cell, fp);
      const double fleck = rand01(static_cast<std::int64_t>(std::floor(u / fleck_cell)),
                                  static_cast<std::int64_t>(std::floor(v / fleck_cell)), s + 3) > 0.93 ? 1.0 : 0.0;
      const double fl = lerp(0.07, fleck, fw);
      return mix(m.a * tile * (1.0 + 0.25 * speck + 0.08 * blotch), m.b, 0.6 * fl);
    }
    case TextureKind::CeilingTiles: {
      const double T = 0.6;
      const double lu = u - T * std::floor(u / T), lv = v - T * std::floor(v / T);
      const double grid = std::max(line_cover(std::min(lu, T - lu), 0.024, fp), line_cover(std::min(lv, T - lv), 0.024, fp));
      const double fiss = value_noise(u * 150, v * 150, s) > 0.55 ? 1.0 : 0.0;
      const double fw = resolved(1.0 / 150.0, fp);
      const Vec3 tile = m.a * (1.0 + 0.05 * fbm(u, v, s + 1, 4, 20.0, fp) - 0.12 * lerp(0.12, fiss, fw));
      return mix(tile, m.b, grid);
    }
    case TextureKind::Wood: {
      const bool along_u = hit.size.x() >= hit.size.y();
      const double g = along_u ? wood_grain(u, v, s, fp) : wood_grain(v, u, s, fp);
      return mix(m.a, m.b, 0.25) * (0.8 + 0.35 * g);
    }
    case TextureKind::Fabric: {
      const double weave = stripes(u / 0.0025, 0.0025, fp) * stripes(v / 0.0025, 0.0025, fp);
      return m.a * (1.0 + 0.15 * weave + 0.12 * fbm(u, v, s, 4, 6.0, fp) + 0.08 * fbm(u, v, s + 1, 2, 120.0, fp));
    }
    case TextureKind::Metal: {
      Vec3 c = m.a * (1.0 + 0.05 * fbm(u * 0.02, v, s, 3, 200.0, fp) + 0.04 * fbm(u, v, s + 1, 3, 2.0, fp));
      if (hit.front) {
        const double drawer = 0.3;
        const double dv = hit.size.y() - v;  // from the top
        const double k = std::floor(dv / drawer);
        const double ld = dv - k * drawer;
        c *= 1.0 - 0.6 * line_cover(std::min(ld, drawer - ld), 0.003, fp);
        if (std::abs(ld - 0.05) < 0.012 && std::abs(u - 0.5 * hit.size.x()) < 0.07) c = Vec3(0.04, 0.04, 0.045);
      }
      return c;
    }
    case TextureKind::Painting: {
      const double frame = 0.04;
      const Vec3 frame_col = (s % 3 == 0) ? Vec3(0.02, 0.02, 0.02) : (s % 3 == 1) ? Vec3(0.35, 0.25, 0.08) : Vec3(0.6, 0.6, 0.58);
      if (!hit.front) return frame_col;
      const double in_u = u - frame, in_v = v - frame;
      const double w = hit.size.x() - 2 * frame, h = hit.size.y() - 2 * frame;
      if (in_u < 0 || in_v < 0 || in_u > w || in_v > h) return frame_col * (0.9 + 0.15 * fbm(u, v, s, 3, 30, fp));
      const double scale = std::max(w, h);
      return painting(m, in_u / scale, in_v / scale, fp / scale);
    }
    case TextureKind::Poster: {
      const Vec3 paper(0.78, 0.77, 0.72);
      if (!hit.front) return paper;
      const double W = hit.size.x(), H = hit.size.y(), margin = 0.035;
      const double top = H - v;  // from the top edge
      if (u < margin || u > W - margin || v < margin || top < margin) return paper;
      if (top < 0.14) {  // title band with large letters
        const double ink = text_ink(u - margin, top - margin, s + 7, 0.1, fp);
        return mix(m.a, paper, ink > 0.5 ? 0.9 : ink * 0.9);
      }
      const double pic_top = 0.17, pic_h = 0.3 * H;
      if (top > pic_top && top < pic_top + pic_h) {
        const double x = (u - margin) / (W - 2 * margin), y = (top - pic_top) / pic_h;
        Material pm = m;
        pm.seed = s | 1u;  // abstract
        return painting(pm, x, y * pic_h / (W - 2 * margin), fp / (W - 2 * margin));
      }
      const double ink = text_ink(u - margin, top - pic_top - pic_h, s + 3, 0.022, fp);
      return mix(paper, Vec3(0.03, 0.03, 0.04), ink);
    }
    case TextureKind::Bookshelf: {
      if (!hit.front) return m.a * (0.85 + 0.3 * wood_grain(u, v, s, fp));
      const double side = 0.022, pitch = 0.36;
      const double W = hit.size.x(), H = hit.size.y();
      if (u < side || u > W - side || v < 0.08 || v > H - side) return m.a * (0.85 + 0.3 * wood_grain(u, v, s, fp));
      const double sv = v - 0.08, shelf = std::floor(sv / pitch), lv = sv - shelf * pitch;
      if (lv < 0.02) return m.a * (0.85 + 0.3 * wood_grain(u, v, s + 1, fp));
      // Books: 4 cm slots, each split into one or two spines.
      const auto si = static_cast<std::int64_t>(shelf);
      const double slot = 0.04, lu = u - side;
      const auto k = static_cast<std::int64_t>(std::floor(lu / slot));
      const double split = 0.3 + 0.4 * rand01(k, si, s);
      const double in = lu / slot - k;
      const std::int64_t book = 2 * k + (in > split ? 1 : 0);
      if (rand01(book, si, s + 1) < 0.08) return Vec3(0.03, 0.025, 0.02);  // a gap: dark back
      const double height = (0.65 + 0.3 * rand01(book, si, s + 2)) * (pitch - 0.02);
      if (lv - 0.02 > height) return Vec3(0.03, 0.025, 0.02);
      const Vec3 colour = palette_colour(s, static_cast<int>(book * 7 + si * 131));
      const double edge = line_cover(in < split ? std::min(in, split - in) * slot : std::min(in - split, 1 - in) * slot,
                                     0.0015, fp);
      const double y = (lv - 0.02) / height;
      const double band = (std::abs(y - 0.12) < 0.025 || std::abs(y - 0.85) < 0.02) ? 1.0 : 0.0;
      Vec3 c = mix(colour, Vec3(0.75, 0.65, 0.35), 0.6 * band * resolved(0.01, fp));
      c *= 0.9 + 0.1 * fbm(u, v, s + 5, 3, 80, fp);
      return c * (1.0 - 0.6 * edge);
    }
    case TextureKind::Door: {
      Vec3 c = m.a * (1.0 + 0.04 * fbm(u, v, s, 4, 3.0, fp));
      if (!hit.front) return c;
      const double W = hit.size.x();
      auto panel = [&](double v0, double v1) {
        const double du = std::min(std::abs(u - 0.15), std::abs(u - (W - 0.15)));
        const double dv = std::min(std::abs(v - v0), std::abs(v - v1));
        const bool in_u = u > 0.15 - 0.004 && u < W - 0.15 + 0.004, in_v = v > v0 - 0.004 && v < v1 + 0.004;
        return std::max(in_v ? line_cover(du, 0.008, fp) : 0.0, in_u ? line_cover(dv, 0.008, fp) : 0.0);
      };
      const double p = std::max(panel(0.15, 0.95), panel(1.15, 1.9));
      c *= 1.0 - 0.45 * p;
      if (std::abs(v - 1.0) < 0.012 && u > W - 0.16 && u < W - 0.05) c = Vec3(0.55, 0.55, 0.52);
      return c;
    }
    case TextureKind::Screen: {
      if (!hit.front || u < 0.02 || v < 0.02 || u > hit.size.x() - 0.02 || v > hit.size.y() - 0.02)
        return m.a * (1.0 + 0.1 * fbm(u, v, s, 2, 30, fp));
      if (emissive) *emissive = true;
      const double top = hit.size.y() - 0.02 - v;
      if (top < 0.025) return Vec3(0.10, 0.16, 0.35);
      const double ink = text_ink(u - 0.03, top - 0.035, s, 0.012, fp);
      return mix(Vec3(0.7, 0.7, 0.68), Vec3(0.05, 0.05, 0.07), ink);
    }
    case TextureKind::LightPanel: {
      if (emissive) *emissive = true;
      const double lu = u - 0.1 * std::floor(u / 0.1);
      return m.a * (1.0 - 0.25 * line_cover(std::min(lu, 0.1 - lu), 0.008, fp));
    }
  }
  return m.a;
}

}  // namespace vinav::sim
