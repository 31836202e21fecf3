// Ring descriptors: a precomputed sampling template per option set, gradients from the keypoint's pyramid level.
#include "vinav/frontend/ring_descriptor.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>
#include "simd_lanes.h"
#include "vinav/sensors/enum_names.h"
#include "vinav/sensors/field_check.h"

namespace vinav {

namespace {
constexpr EnumName<RingVariant> kRingVariantNames[] = {{RingVariant::kPaper, "paper"}, {RingVariant::kRadial, "radial"}};
}  // namespace

bool parse_ring_variant(const std::string& name, RingVariant* out) {
  return parse_enum_name(kRingVariantNames, name, out);
}

std::string to_string(RingVariant v) { return enum_to_name(kRingVariantNames, v); }

std::vector<std::string> ring_variant_names() { return enum_value_names(kRingVariantNames); }

bool RingDescriptorOptions::IsValid(std::string* error) const {
  // The one place of these ranges: the pipeline config reports a broken one at its key (features.ring.<field>).
  return FieldCheck(error)
      .integer("rings", rings, 1, 32)
      .integer("angle_bins", angle_bins, 2, 64)
      .number("radius_px", radius_px, Bounds::closed(1.0, 128.0))
      .number("radius_sigmas", radius_sigmas, Bounds::closed(1.0, 64.0))
      .number("weight_sigma", weight_sigma, Bounds::positive())
      .integer("samples", samples, 5, 101)
      .number("clamp", clamp, Bounds::open_closed(0.0, 1.0))
      .integer("harmonics", harmonics, 0, 4)
      .rule("harmonics", harmonics == 0 || variant != RingVariant::kPaper, "harmonics apply to the radial variant only")
      .number("harmonic_weight", harmonic_weight, Bounds::positive())
      .ok();
}

RingDescriptorOptions paper_ring_options() {
  RingDescriptorOptions o;
  o.variant = RingVariant::kPaper;
  o.rings = 8;
  o.angle_bins = 8;
  o.radius_px = 8.0;
  o.equal_area_rings = false;
  o.soft_rings = false;
  o.soft_angles = false;
  o.weight_sigma = 0.5;  // a = 4 px
  return o;
}

RingDescriptorOptions radial_ring_options() { return RingDescriptorOptions{}; }

namespace {

constexpr float kPiF = 3.14159265358979f;  // float: the SSE2 atan2 works in single precision
constexpr float kTwoPiF = 2.0f * kPiF;

// atan2 in (−π, π], max error ≈ 1e-4 rad (minimax polynomial on [0, 1]); 0 for (0, 0).
inline float fast_atan2(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  if (mx == 0.0f) return 0.0f;
  const float a = mn / mx, s = a * a;
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
  if (ay > ax) r = 1.57079637f - r;
  if (x < 0) r = kPiF - r;
  if (y < 0) r = -r;
  return r;
}

// atan2 mapped to [0, 2π); 0 for (0, 0). Same polynomial as fast_atan2.
inline float atan2_positive(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float mx = std::max(ax, ay), mn = std::min(ax, ay);
  const float a = mn / std::max(mx, 1e-30f), s = a * a;
  float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
  r = ay > ax ? 1.57079637f - r : r;
  r = x < 0 ? kPiF - r : r;
  r = y < 0 ? kTwoPiF - r : r;
  return r >= kTwoPiF ? 0.0f : r;
}

// The vector kernels below are written once over a lanes type: Sse2Lanes (4 floats) here, Avx2Lanes (8 floats,
// chosen at run time) further down. Only plain IEEE operations (no fused multiply-add) in the scalar code's order,
// so every width gives the same floats as the scalar path.
#if defined(__SSE2__)
using simd::Sse2Lanes;
#endif

// atan2_positive of kWidth lanes at once.
template <class L>
typename L::F atan2_positive_lanes(typename L::F y, typename L::F x) {
  using F = typename L::F;
  const F zero = L::splat(0.0f), two_pi = L::splat(kTwoPiF);
  const F ax = L::abs(x), ay = L::abs(y);
  const F mx = L::max(ax, ay), mn = L::min(ax, ay);
  const F a = L::div(mn, L::max(mx, L::splat(1e-30f))), s = L::mul(a, a);
  F r = L::mul(L::add(L::mul(L::splat(-0.0464964749f), s), L::splat(0.15931422f)), s);  // ((c0·s + c1)·s − c2)·s·a + a
  r = L::add(L::mul(L::mul(L::sub(r, L::splat(0.327622764f)), s), a), a);
  r = L::select(L::less(ax, ay), L::sub(L::splat(1.57079637f), r), r);
  r = L::select(L::less(x, zero), L::sub(L::splat(kPiF), r), r);
  r = L::select(L::less(y, zero), L::sub(two_pi, r), r);
  return L::keep(L::less(r, two_pi), r);
}

// Magnitude and atan2_positive of n gradients (gr, gt), four at a time where SSE2 exists: GCC keeps the scalar loop
// scalar (its selects are not if-converted without -ffinite-math-only, which would break isfinite checks elsewhere).
void magnitude_and_angle(const float* gr, const float* gt, int n, float* mag, float* ang) {
  int j = 0;
#if defined(__SSE2__)
  using L = Sse2Lanes;
  for (; j + L::kWidth <= n; j += L::kWidth) {
    const L::F x = L::load(gr + j), y = L::load(gt + j);
    L::store(mag + j, L::sqrt(L::add(L::mul(x, x), L::mul(y, y))));
    L::store(ang + j, atan2_positive_lanes<L>(y, x));
  }
#endif
  for (; j < n; ++j) {
    mag[j] = std::sqrt(gr[j] * gr[j] + gt[j] * gt[j]);
    ang[j] = atan2_positive(gt[j], gr[j]);
  }
}

// One sample of the disc, in units of the radius R: offset, ring votes, weight and its radial direction.
struct Sample {
  float ux, uy;       // offset / R
  float phi;          // direction keypoint -> sample (radial), radians
  float cphi, sphi;   // its cosine and sine
  int ring0, ring1;   // ring votes (ring1 = -1: none)
  float w0, w1;       // weight of each ring vote, Gaussian and area element included
  int offset0, offset1;  // ring0 · bins and (ring1, or ring0 when none: w1 = 0) · bins, into the histogram
};

// cos / sin of f·phi, f = 1 … 4, of one sample (only read when harmonics are on; kept apart to keep Sample small).
struct Harmonics {
  float cs[4], sn[4];
};

// One row of the square sampling grid: its offset / R, the grid columns inside the disc, and the template index of
// the first of them (the template holds the disc's samples row by row).
struct GridRow {
  float uy;
  int ix_lo, ix_hi;
  int j0;
};

std::vector<Sample> make_template(const RingDescriptorOptions& o, std::vector<Harmonics>* harmonics,
                                  std::vector<GridRow>* grid_rows, std::vector<float>* grid_u) {
  std::vector<Sample> t;
  const int n = o.rings;
  auto add = [&](float ux, float uy, float area) {
    const float r = std::sqrt(ux * ux + uy * uy);
    if (r > 1.0f) return;
    const float g = area * std::exp(-r * r / (2.0f * static_cast<float>(o.weight_sigma * o.weight_sigma)));
    const float rc = (o.equal_area_rings ? r * r : r) * n;  // ring coordinate in [0, n]
    const float phi = fast_atan2(uy, ux);
    Sample s{ux, uy, phi, r > 0 ? ux / r : 1.0f, r > 0 ? uy / r : 0.0f, 0, -1, g, 0.0f, 0, 0};
    Harmonics hs;
    for (int f = 0; f < 4; ++f) {
      hs.cs[f] = std::cos((f + 1) * phi);
      hs.sn[f] = std::sin((f + 1) * phi);
    }
    if (o.soft_rings) {
      const float c = rc - 0.5f;
      const int r0 = static_cast<int>(std::floor(c));
      const float f = c - r0;
      if (r0 < 0) {
        s.ring0 = 0;
      } else if (r0 >= n - 1) {
        s.ring0 = n - 1;
      } else {
        s.ring0 = r0;
        s.ring1 = r0 + 1;
        s.w0 = g * (1.0f - f);
        s.w1 = g * f;
      }
    } else {
      s.ring0 = std::min(n - 1, static_cast<int>(rc));
    }
    s.offset0 = s.ring0 * o.angle_bins;
    s.offset1 = (s.ring1 >= 0 ? s.ring1 : s.ring0) * o.angle_bins;
    t.push_back(s);
    if (harmonics) harmonics->push_back(hs);
  };
  if (o.variant == RingVariant::kPaper) {
    // Integer pixel offsets within radius_px (the paper's disc on the pixel grid).
    const int rad = static_cast<int>(std::floor(o.radius_px));
    for (int dy = -rad; dy <= rad; ++dy)
      for (int dx = -rad; dx <= rad; ++dx)
        add(static_cast<float>(dx / o.radius_px), static_cast<float>(dy / o.radius_px), 1.0f);
  } else if (o.polar_sampling) {
    const int nr = std::max(2, o.samples / 2), na = 2 * o.samples;
    for (int j = 0; j < nr; ++j) {
      const float r = (j + 0.5f) / nr;
      for (int m = 0; m < na; ++m) {
        const float th = kTwoPiF * m / na;
        add(r * std::cos(th), r * std::sin(th), r);  // area element ∝ r (constant factors cancel in normalise)
      }
    }
  } else {
    const float step = 2.0f / (o.samples - 1);
    for (int i = 0; i < o.samples; ++i) grid_u->push_back(-1.0f + i * step);
    for (int iy = 0; iy < o.samples; ++iy) {
      GridRow row{-1.0f + iy * step, -1, -2, static_cast<int>(t.size())};
      for (int ix = 0; ix < o.samples; ++ix) {
        const size_t before = t.size();
        add(-1.0f + ix * step, -1.0f + iy * step, 1.0f);
        if (t.size() == before) continue;
        if (row.ix_lo < 0) row.ix_lo = ix;
        row.ix_hi = ix;
      }
      if (row.ix_lo >= 0) grid_rows->push_back(row);
    }
  }
  return t;
}

// The template of the default path (square grid, soft rings and angles, no harmonics) as arrays, so four
// consecutive samples of a grid row load their radial direction, histogram offsets and ring weights at once.
// Seven zero entries pad the end: the last group of a row may read past its last sample (those lanes are dropped).
struct SoftVoteTable {
  std::vector<float> cphi, sphi, w0, w1;
  std::vector<int> offset0, offset1;
  // offset0 / offset1: the start of the sample's two ring rows in a PairedHistogram of `bins` angle bins.
  SoftVoteTable(const std::vector<Sample>& t, int bins) {
    for (const Sample& s : t) {
      cphi.push_back(s.cphi), sphi.push_back(s.sphi), w0.push_back(s.w0), w1.push_back(s.w1);
      offset0.push_back(s.offset0 / bins * (bins + 1)), offset1.push_back(s.offset1 / bins * (bins + 1));
    }
    for (int k = 0; k < 7; ++k) {
      cphi.push_back(1), sphi.push_back(0), w0.push_back(0), w1.push_back(0);
      offset0.push_back(0), offset1.push_back(0);
    }
  }
};

// A ring × angle histogram whose ring rows have one more column: column `bins` stands for bin 0, so the two angle
// bins a sample votes into (b, b + 1 mod bins) are always adjacent and one 2-float add casts both votes of a ring.
// kCopies of it, taken in turn by consecutive samples (which vote into the same bins), cut the chains of dependent
// read-modify-writes through memory that bound the vote loop: with 4, a sample's add no longer waits for the one
// before it in the same bin (2 copies left the loop latency-bound).
struct PairedHistogram {
  static constexpr int kCopies = 4;
  int rings, bins, stride;  // stride: floats per copy
  std::vector<float> h;     // kCopies copies, back to back
  PairedHistogram(int rings_, int bins_) : rings(rings_), bins(bins_), stride(rings_ * (bins_ + 1)) {
    h.resize(static_cast<size_t>(kCopies) * stride);
  }
  void clear() { std::fill(h.begin(), h.end(), 0.0f); }
  float* copy(int n) { return h.data() + (n % kCopies) * stride; }
  // The plain rings × bins histogram: the copies summed, the extra column folded back into bin 0.
  void fold_into(float* out) const {
    for (int r = 0; r < rings; ++r) {
      const auto sum = [&](int b) {
        float v = 0;
        for (int c = 0; c < kCopies; ++c) v += h[c * stride + r * (bins + 1) + b];
        return v;
      };
      for (int b = 0; b < bins; ++b) out[r * bins + b] = sum(b);
      out[r * bins] += sum(bins);
    }
  }
};

// p[0] += v[0], p[1] += v[1] as one 2-float load, add and store.
inline void add_pair(float* p, const float* v) {
#if defined(__SSE2__)
  const __m128 zero = _mm_setzero_ps();
  const __m128 sum = _mm_add_ps(_mm_loadl_pi(zero, reinterpret_cast<const __m64*>(p)),
                                _mm_loadl_pi(zero, reinterpret_cast<const __m64*>(v)));
  _mm_storel_pi(reinterpret_cast<__m64*>(p), sum);
#else
  p[0] += v[0], p[1] += v[1];
#endif
}

// Where the votes of each sample of a grid row go: at[k][q] = the first of the two adjacent PairedHistogram entries
// of ring k (0: the sample's first ring, 1: its second), amount[k][2q], [2q + 1] = what each gets. Room for n
// samples and the seven dropped lanes of a last group.
struct RowVotes {
  std::vector<int> at[2];
  std::vector<float> amount[2];
  explicit RowVotes(int n) {
    for (int k = 0; k < 2; ++k) at[k].resize(n + 7), amount[k].resize(2 * (n + 7));
  }
};

// The votes of one sample: gradient (gx, gy) rotated into the radial frame, its magnitude split between the two
// angle bins around its orientation and between the sample's two rings (w0, w1).
inline void soft_votes_of_sample(const SoftVoteTable& tb, int j, float gx, float gy, int bins, float bin_scale,
                                 RowVotes* v, int q) {
  const float r = gx * tb.cphi[j] + gy * tb.sphi[j], t = gy * tb.cphi[j] - gx * tb.sphi[j];
  const float m = std::sqrt(r * r + t * t);
  const float c = atan2_positive(t, r) * bin_scale + 0.5f;  // in [0.5, bins + 0.5]
  int b0 = static_cast<int>(c) - 1;                         // floor(c) − 1: bin centres at (b + 0.5)
  const float f = c - 1.0f - b0;
  b0 += b0 < 0 ? bins : 0;  // b0 + 1 is the next bin, or the extra column (bin 0) of a PairedHistogram
  const float m1 = m * f, m0 = m - m1;
  v->at[0][q] = tb.offset0[j] + b0, v->amount[0][2 * q] = tb.w0[j] * m0, v->amount[0][2 * q + 1] = tb.w0[j] * m1;
  v->at[1][q] = tb.offset1[j] + b0, v->amount[1][2 * q] = tb.w1[j] * m0, v->amount[1][2 * q + 1] = tb.w1[j] * m1;
}

// The votes of grid columns a … b of one row whose gradient lines are blended into `line` (starting at column x0s[a]):
// the horizontal bilinear blend, the rotation, magnitude, angle and bin split, kWidth samples at a time (the same
// operations in the same order as soft_votes_of_sample, so the same floats). j0 = template index of a.
// A last group of fewer than kWidth samples repeats column b in its spare lanes and drops their votes; fx must have
// seven readable entries past b. Returns how many votes (one per sample) it wrote.
template <class L>
int soft_votes_of_row_lanes(const SoftVoteTable& tb, int j0, int a, int b, const float* line, const int* x0s,
                            const float* fx, int bins, float bin_scale, RowVotes* v) {
  using F = typename L::F;
  using I = typename L::I;
  constexpr int W = L::kWidth;
  const int xa = x0s[a];
  int q = 0;
  const F one = L::splat(1.0f), half = L::splat(0.5f), scale = L::splat(bin_scale);
  const I zero_i = L::splat(0), one_i = L::splat(1), bins_i = L::splat(bins);
  for (int ix = a; ix <= b; ix += W) {
    const int j = j0 + ix - a;
    const float* lp[W];
    for (int k = 0; k < W; ++k) lp[k] = line + 2 * (x0s[std::min(ix + k, b)] - xa);
    F g0, g1, g2, g3;
    L::load_transposed(lp, &g0, &g1, &g2, &g3);
    const F f = L::load(fx + ix), f0 = L::sub(one, f);
    const F gx = L::add(L::mul(f0, g0), L::mul(f, g2));
    const F gy = L::add(L::mul(f0, g1), L::mul(f, g3));
    const F cp = L::load(&tb.cphi[j]), sp = L::load(&tb.sphi[j]);
    const F x = L::add(L::mul(gx, cp), L::mul(gy, sp));
    const F y = L::sub(L::mul(gy, cp), L::mul(gx, sp));
    const F m = L::sqrt(L::add(L::mul(x, x), L::mul(y, y)));
    const F c = L::add(L::mul(atan2_positive_lanes<L>(y, x), scale), half);
    I b0 = L::sub(L::truncate(c), one_i);
    const F frac = L::sub(L::sub(c, one), L::to_float(b0));
    b0 = L::add(b0, L::keep(L::greater(zero_i, b0), bins_i));
    const F m1 = L::mul(m, frac), m0 = L::sub(m, m1);
    const I o0 = L::load(&tb.offset0[j]), o1 = L::load(&tb.offset1[j]);
    const F w0 = L::load(&tb.w0[j]), w1 = L::load(&tb.w1[j]);
    L::store(&v->at[0][q], L::add(o0, b0));
    L::store(&v->at[1][q], L::add(o1, b0));
    L::store_interleaved(&v->amount[0][2 * q], L::mul(w0, m0), L::mul(w0, m1));
    L::store_interleaved(&v->amount[1][2 * q], L::mul(w1, m0), L::mul(w1, m1));
    q += std::min(W, b + 1 - ix);
  }
  return q;
}

// soft_votes_of_row_lanes four samples at a time with SSE2; one at a time without it.
int soft_votes_of_row(const SoftVoteTable& tb, int j0, int a, int b, const float* line, const int* x0s,
                      const float* fx, int bins, float bin_scale, RowVotes* v) {
#if defined(__SSE2__)
  return soft_votes_of_row_lanes<Sse2Lanes>(tb, j0, a, b, line, x0s, fx, bins, bin_scale, v);
#else
  const int xa = x0s[a];
  int q = 0;
  for (int ix = a; ix <= b; ++ix, ++q) {
    const float* lp = line + 2 * (x0s[ix] - xa);
    const float f = fx[ix], f0 = 1 - f;
    soft_votes_of_sample(tb, j0 + ix - a, f0 * lp[0] + f * lp[2], f0 * lp[1] + f * lp[3], bins, bin_scale, v, q);
  }
  return q;
#endif
}

// Columns x, x + 1, … of blended_gradient_line, kWidth at a time while a whole group fits (the same operations as
// its scalar tail, so the same floats); returns the first column left. up, r0, r1, dn: rows y0 − 1 … y0 + 2.
template <class L>
int blended_gradient_lanes(const float* up, const float* r0, const float* r1, const float* dn, float w0, float fy,
                           int x, int xa, int xe, float* l) {
  using F = typename L::F;
  const F half = L::splat(0.5f), a = L::splat(w0), b = L::splat(fy);
  for (; x + L::kWidth <= xe + 1; x += L::kWidth) {
    const F gx0 = L::mul(half, L::sub(L::load(r0 + x + 1), L::load(r0 + x - 1)));
    const F gy0 = L::mul(half, L::sub(L::load(r1 + x), L::load(up + x)));
    const F gx1 = L::mul(half, L::sub(L::load(r1 + x + 1), L::load(r1 + x - 1)));
    const F gy1 = L::mul(half, L::sub(L::load(dn + x), L::load(r0 + x)));
    L::store_interleaved(l + 2 * (x - xa), L::add(L::mul(a, gx0), L::mul(b, gx1)), L::add(L::mul(a, gy0), L::mul(b, gy1)));
  }
  return x;
}

#if defined(VINAV_AVX2_LANES)
#define VINAV_RING_AVX2 1
using simd::Avx2Lanes;
// Eight lanes (AVX2, chosen at run time where the CPU has it). The explicit instantiations and the wrappers between
// push_options and pop_options are compiled for AVX2; the rest of the file is not, so it still runs on any x86-64.
#pragma GCC push_options
#pragma GCC target("avx2")
template Avx2Lanes::F atan2_positive_lanes<Avx2Lanes>(Avx2Lanes::F, Avx2Lanes::F);
template int soft_votes_of_row_lanes<Avx2Lanes>(const SoftVoteTable&, int, int, int, const float*, const int*,
                                                const float*, int, float, RowVotes*);
int soft_votes_of_row_avx2(const SoftVoteTable& tb, int j0, int a, int b, const float* line, const int* x0s,
                           const float* fx, int bins, float bin_scale, RowVotes* v) {
  return soft_votes_of_row_lanes<Avx2Lanes>(tb, j0, a, b, line, x0s, fx, bins, bin_scale, v);
}
template int blended_gradient_lanes<Avx2Lanes>(const float*, const float*, const float*, const float*, float, float,
                                               int, int, int, float*);
int blended_gradient_avx2(const float* up, const float* r0, const float* r1, const float* dn, float w0, float fy, int x,
                          int xa, int xe, float* l) {
  return blended_gradient_lanes<Avx2Lanes>(up, r0, r1, dn, w0, fy, x, xa, xe, l);
}
#pragma GCC pop_options
#endif

inline void prefetch(const float* p) {
#if defined(__SSE2__)
  _mm_prefetch(reinterpret_cast<const char*>(p), _MM_HINT_T0);
#else
  (void)p;
#endif
}

// Central-difference gradient (gx, gy) at column x of row `mid` (up and dn: the rows above and below).
inline void central_difference(const float* up, const float* mid, const float* dn, int x, float* g) {
  g[0] = 0.5f * (mid[x + 1] - mid[x - 1]);
  g[1] = 0.5f * (dn[x] - up[x]);
}

// Central-difference gradients of one pyramid level, interleaved (gx, gy) so a bilinear lookup touches 2 lines;
// written into g's memory when it has the size already (only the one-pixel border is zeroed, not the whole image).
void gradient_of(const cv::Mat& img, cv::Mat& g) {
  g.create(img.size(), CV_32FC2);
  const int rows = img.rows, cols = img.cols;
  std::fill_n(g.ptr<float>(0), 2 * cols, 0.0f);
  std::fill_n(g.ptr<float>(rows - 1), 2 * cols, 0.0f);
  tbb::parallel_for(tbb::blocked_range<int>(1, std::max(1, rows - 1), 32), [&](const tbb::blocked_range<int>& rr) {
    for (int y = rr.begin(); y < rr.end(); ++y) {
      const float* up = img.ptr<float>(y - 1);
      const float* mid = img.ptr<float>(y);
      const float* dn = img.ptr<float>(y + 1);
      float* o = g.ptr<float>(y);
      o[0] = o[1] = o[2 * cols - 2] = o[2 * cols - 1] = 0.0f;
      for (int x = 1; x < cols - 1; ++x) central_difference(up, mid, dn, x, o + 2 * x);
    }
  });
}

// The gradient lines under one grid row, blended vertically, straight from the Gaussian level img: for x = xa … xe,
// l[2 (x − xa)], l[2 (x − xa) + 1] = (1 − fy) · (gx, gy)(y0, x) + fy · (gx, gy)(y0 + 1, x) — the same floats as
// blending two lines of gradient_of's image, from half the bytes, and no pass over the whole level beforehand.
// Needs 1 ≤ y0, y0 + 2 < img.rows, 1 ≤ xa, xe + 1 < img.cols.
void blended_gradient_line(const cv::Mat& img, int y0, float fy, int xa, int xe, bool avx2, float* l) {
  const float w0 = 1 - fy;
  const float* up = img.ptr<float>(y0 - 1);
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y0 + 1);
  const float* dn = img.ptr<float>(y0 + 2);
  int x = xa;
#if defined(VINAV_RING_AVX2)
  if (avx2) x = blended_gradient_avx2(up, r0, r1, dn, w0, fy, x, xa, xe, l);
#else
  (void)avx2;
#endif
#if defined(__SSE2__)
  x = blended_gradient_lanes<Sse2Lanes>(up, r0, r1, dn, w0, fy, x, xa, xe, l);
#endif
  for (; x <= xe; ++x) {
    float g0[2], g1[2];
    central_difference(up, r0, r1, x, g0);
    central_difference(r0, r1, dn, x, g1);
    l[2 * (x - xa)] = w0 * g0[0] + fy * g1[0];
    l[2 * (x - xa) + 1] = w0 * g0[1] + fy * g1[1];
  }
}

void normalise(float* d, int n, float clamp) {
  double ss = 0;
  for (int i = 0; i < n; ++i) ss += double(d[i]) * d[i];
  if (!(ss > 1e-30)) {
    std::fill(d, d + n, 0.0f);
    return;
  }
  float inv = static_cast<float>(1.0 / std::sqrt(ss));
  ss = 0;
  for (int i = 0; i < n; ++i) {
    d[i] = std::min(d[i] * inv, clamp);
    ss += double(d[i]) * d[i];
  }
  inv = static_cast<float>(1.0 / std::sqrt(ss));
  for (int i = 0; i < n; ++i) d[i] *= inv;
}

}  // namespace

cv::Mat describe_rings(const ScaleSpace& ss, const std::vector<DogKeypoint>& kps, const RingDescriptorOptions& o,
                       RingWorkspace* workspace) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("RingDescriptorOptions: " + why);
  const int dim = o.dimension();
  cv::Mat out = cv::Mat::zeros(static_cast<int>(kps.size()), dim, CV_32F);
  if (kps.empty() || ss.empty()) return o.quantise ? cv::Mat::zeros(out.size(), CV_8U) : out;
  const int s = ss.layers_per_octave;
  const int n_levels = s + 3;
  const double sub_offset = ss.first_octave < 0 ? -0.25 : 0.0;
  const int input_octave = ss.first_octave < 0 ? 1 : 0;  // octave whose pixels are input pixels

  // Which pyramid level each keypoint samples.
  std::vector<int> level(kps.size());
  for (size_t i = 0; i < kps.size(); ++i) {
    if (o.variant == RingVariant::kPaper) {
      level[i] = std::min<int>(input_octave, static_cast<int>(ss.gaussian.size()) - 1) * n_levels;
    } else {
      const int l = std::clamp(static_cast<int>(std::lround(kps[i].layer + kps[i].layer_offset)), 0, n_levels - 1);
      level[i] = kps[i].octave * n_levels + l;
    }
  }
  std::vector<int> used(level);
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  std::vector<Harmonics> tmpl_h;
  std::vector<GridRow> grid_rows;
  std::vector<float> grid_u;
  const std::vector<Sample> tmpl = make_template(o, &tmpl_h, &grid_rows, &grid_u);
  const bool on_grid = !grid_rows.empty();
  const float grid_step = 2.0f / (o.samples - 1);
  // The default (grid, soft angles, no harmonics) votes row by row from the blended gradient lines, vectorised.
  const bool row_votes = on_grid && o.harmonics == 0 && o.soft_angles && o.variant == RingVariant::kRadial;
  const SoftVoteTable table(row_votes ? tmpl : std::vector<Sample>(), o.angle_bins);
  // Gradient images of the levels used; the row votes compute their gradients from the Gaussian level instead.
  RingWorkspace local;
  std::vector<cv::Mat>& grads = (workspace ? *workspace : local).gradients;
  grads.resize(ss.gaussian.size() * n_levels);
  if (!row_votes)
    tbb::parallel_for(0, static_cast<int>(used.size()), [&](int j) {
      const int id = used[j];
      gradient_of(ss.gaussian[id / n_levels][id % n_levels], grads[id]);
    });
#if defined(VINAV_RING_AVX2)
  const bool use_avx2 = __builtin_cpu_supports("avx2");
#else
  const bool use_avx2 = false;
#endif
  const int bins = o.angle_bins;
  const int base = o.rings * bins, H = o.harmonics;
  const float bin_scale = bins / kTwoPiF;
  // Keypoints come strongest first, scattered over the image; described in level-then-row order instead, neighbours
  // share the gradient rows already in cache (the gradient images are far larger than the cache).
  std::vector<int> order(kps.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (level[a] != level[b]) return level[a] < level[b];
    if (kps[a].y != kps[b].y) return kps[a].y < kps[b].y;
    return a < b;
  });
  tbb::parallel_for(tbb::blocked_range<int>(0, static_cast<int>(kps.size()), 16), [&](const tbb::blocked_range<int>& range) {
    std::vector<float> hist(dim), hist2(base), cplx(2 * H * base);
    const int n_tmpl = static_cast<int>(tmpl.size());
    std::vector<float> buf_r(n_tmpl), buf_t(n_tmpl), buf_m(n_tmpl), buf_a(n_tmpl);
    std::vector<int> buf_j(n_tmpl);
    const int ns = static_cast<int>(grid_u.size());
    std::vector<float> xs(ns), fx(ns + 7), line;
    std::vector<int> x0s(ns);
    RowVotes votes(row_votes ? ns : 0);
    PairedHistogram paired(row_votes ? o.rings : 0, bins);
    for (int oi = range.begin(); oi < range.end(); ++oi) {
      const int i = order[oi];
      const DogKeypoint& k = kps[i];
      const int id = level[i];
      const int oc = id / n_levels;
      const double scale = ss.octave_scale(oc);
      const cv::Mat& level_image = ss.gaussian[oc][id % n_levels];
      const cv::Mat& g = grads[id];  // empty with row votes
      const int rows = level_image.rows, cols = level_image.cols;
      std::fill(hist.begin(), hist.end(), 0.0f);
      std::fill(cplx.begin(), cplx.end(), 0.0f);
      if (o.variant == RingVariant::kPaper) {
        // Integer pixels around the rounded keypoint, absolute orientation, hard bins, then sort each ring.
        const int cx = static_cast<int>(std::lround((k.x - sub_offset) / scale));
        const int cy = static_cast<int>(std::lround((k.y - sub_offset) / scale));
        const float radius = static_cast<float>(o.radius_px / scale);
        for (const Sample& t : tmpl) {
          const int x = cx + static_cast<int>(std::lround(t.ux * radius));
          const int y = cy + static_cast<int>(std::lround(t.uy * radius));
          if (x < 1 || y < 1 || x >= cols - 1 || y >= rows - 1) continue;
          const float* gp = g.ptr<float>(y) + 2 * x;
          const float gx = gp[0], gy = gp[1];
          const float mag = std::sqrt(gx * gx + gy * gy);
          if (mag == 0.0f) continue;
          float a = fast_atan2(gy, gx);
          if (a < 0) a += kTwoPiF;
          const int b = std::min(bins - 1, static_cast<int>(a * bin_scale));
          hist[t.ring0 * bins + b] += t.w0 * mag;
        }
        for (int r = 0; r < o.rings; ++r)
          std::sort(hist.begin() + r * bins, hist.begin() + (r + 1) * bins, std::greater<float>());
      } else {
        const float kx = static_cast<float>((k.x - sub_offset) / scale), ky = static_cast<float>((k.y - sub_offset) / scale);
        const float sigma_oct = static_cast<float>(ss.sigma * std::pow(2.0, (k.layer + k.layer_offset) / s));
        const float radius = static_cast<float>(o.radius_sigmas) * sigma_oct;
        // Pass 1: bilinear gradient at each sample inside the level, rotated into the sample's radial frame.
        int n = 0;
        const auto rotate_into_radial = [&](int j, float gx, float gy) {
          // In the radial frame of the sample, the gradient's angle is its orientation relative to the direction
          // keypoint -> sample, which a rotation of the image leaves unchanged.
          const Sample& t = tmpl[j];
          buf_r[n] = gx * t.cphi + gy * t.sphi;
          buf_t[n] = gy * t.cphi - gx * t.sphi;
          buf_j[n] = j;
          ++n;
        };
        if (on_grid) {
          // A grid row of samples shares y and a grid column shares x: the two gradient lines under a row are blended
          // vertically once (contiguous, vectorised), then each sample blends horizontally — the same bilinear
          // value as below at a fraction of the loads. Validity is separable too (x and y inside the level).
          if (row_votes) paired.clear();
          int n_votes = 0;
          int vx_lo = ns, vx_hi = -1;
          for (int ix = 0; ix < ns; ++ix) {
            const float x = kx + grid_u[ix] * radius;
            if (!(x >= 1.0f) || static_cast<int>(x) >= cols - 2) continue;
            vx_lo = std::min(vx_lo, ix), vx_hi = ix;
            x0s[ix] = static_cast<int>(x);
            fx[ix] = x - x0s[ix];
          }
          for (const GridRow& gr : grid_rows) {
            const float y = ky + gr.uy * radius;
            if (!(y >= 1.0f)) continue;
            const int y0 = static_cast<int>(y);
            if (y0 >= rows - 2) continue;
            const int a = std::max(gr.ix_lo, vx_lo), b = std::min(gr.ix_hi, vx_hi);
            if (a > b) continue;
            const float fy = y - y0, gy0 = 1 - fy;
            const int xa = x0s[a], len = 2 * (x0s[b] + 2 - xa);
            if (static_cast<int>(line.size()) < len) line.resize(len);
            float* l = line.data();
            if (row_votes) {
              blended_gradient_line(level_image, y0, fy, xa, x0s[b] + 1, use_avx2, l);
            } else {
              const float* p0 = g.ptr<float>(y0) + 2 * xa;
              const float* p1 = p0 + g.step1();
              for (int q = 0; q < len; ++q) l[q] = gy0 * p0[q] + fy * p1[q];
            }
            if (row_votes) {
              // The next row's level lines are fetched while this row votes (its loads would otherwise wait behind
              // this row's arithmetic: the lines are L1 misses).
              const int y_next = static_cast<int>(ky + (gr.uy + grid_step) * radius);
              if (y_next >= 1 && y_next < rows - 2)
                for (int q = 0; q < len / 2 + 2; q += 16)
                  for (int dy = -1; dy <= 2; ++dy) prefetch(level_image.ptr<float>(y_next + dy) + xa - 1 + q);
#if defined(VINAV_RING_AVX2)
              const int cnt = use_avx2 ? soft_votes_of_row_avx2(table, gr.j0 + a - gr.ix_lo, a, b, l, x0s.data(),
                                                                fx.data(), bins, bin_scale, &votes)
                                       : soft_votes_of_row(table, gr.j0 + a - gr.ix_lo, a, b, l, x0s.data(),
                                                           fx.data(), bins, bin_scale, &votes);
#else
              const int cnt = soft_votes_of_row(table, gr.j0 + a - gr.ix_lo, a, b, l, x0s.data(), fx.data(), bins,
                                                bin_scale, &votes);
#endif
              // Plain pointers: through the vectors, every store into the histogram would reload them.
              const int *at0 = votes.at[0].data(), *at1 = votes.at[1].data();
              const float *amount0 = votes.amount[0].data(), *amount1 = votes.amount[1].data();
              for (int q = 0; q < cnt; ++q, ++n_votes) {
                float* h = paired.copy(n_votes);
                add_pair(h + at0[q], amount0 + 2 * q);
                add_pair(h + at1[q], amount1 + 2 * q);
              }
              continue;
            }
            for (int ix = a; ix <= b; ++ix) {
              const float* lp = l + 2 * (x0s[ix] - xa);
              const float f = fx[ix], f0 = 1 - f;
              rotate_into_radial(gr.j0 + ix - gr.ix_lo, f0 * lp[0] + f * lp[2], f0 * lp[1] + f * lp[3]);
            }
          }
          if (row_votes) paired.fold_into(hist.data());
        } else {
          for (int j = 0; j < n_tmpl; ++j) {
            const Sample& t = tmpl[j];
            const float x = kx + t.ux * radius, y = ky + t.uy * radius;
            if (!(x >= 1.0f && y >= 1.0f)) continue;
            const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);  // floor: x, y ≥ 1
            if (x0 >= cols - 2 || y0 >= rows - 2) continue;
            const float fx = x - x0, fy = y - y0;
            const float* p0 = g.ptr<float>(y0) + 2 * x0;
            const float* p1 = p0 + g.step1();
            const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
            rotate_into_radial(j, w00 * p0[0] + w01 * p0[2] + w10 * p1[0] + w11 * p1[2],
                               w00 * p0[1] + w01 * p0[3] + w10 * p1[1] + w11 * p1[3]);
          }
        }
        // Pass 2: magnitude and angle in [0, 2π).
        magnitude_and_angle(buf_r.data(), buf_t.data(), n, buf_m.data(), buf_a.data());
        // Pass 3: votes. The plain soft histogram off the grid has its own loop: no harmonics, no branches.
        if (H == 0 && o.soft_angles && !row_votes) {
          // Neighbouring samples vote into the same bins: alternating two histograms halves the chains of dependent
          // read-modify-writes through memory, which bound this loop.
          std::fill(hist2.begin(), hist2.end(), 0.0f);
          float* hs[2] = {hist.data(), hist2.data()};
          for (int j = 0; j < n; ++j) {
            const Sample& t = tmpl[buf_j[j]];
            const float c = buf_a[j] * bin_scale + 0.5f;  // in [0.5, bins + 0.5]
            int b0 = static_cast<int>(c) - 1;              // floor(c) − 1: bin centres at (b + 0.5)
            const float f = c - 1.0f - b0;
            int b1 = b0 + 1;
            b0 += b0 < 0 ? bins : 0;
            b1 -= b1 >= bins ? bins : 0;
            const float m1 = buf_m[j] * f, m0 = buf_m[j] - m1;
            float* h0 = hs[j & 1] + t.offset0;
            float* h1 = hs[j & 1] + t.offset1;
            h0[b0] += t.w0 * m0;
            h0[b1] += t.w0 * m1;
            h1[b0] += t.w1 * m0;
            h1[b1] += t.w1 * m1;
          }
          for (int b = 0; b < base; ++b) hist[b] += hist2[b];
        }
        for (int j = 0; j < n && !(H == 0 && o.soft_angles); ++j) {
          const float mag = buf_m[j];
          if (mag == 0.0f) continue;
          const Sample& t = tmpl[buf_j[j]];
          const Harmonics& th = tmpl_h[buf_j[j]];
          const float a = buf_a[j];
          // Vote v into (ring, bin): the plain histogram and, per harmonic, the real and imaginary parts.
          auto vote = [&](int ring, int bin, float v) {
            hist[ring * bins + bin] += v;
            for (int f = 0; f < H; ++f) {
              float* c = &cplx[2 * ((f * o.rings + ring) * bins + bin)];
              c[0] += v * th.cs[f];
              c[1] -= v * th.sn[f];
            }
          };
          if (o.soft_angles) {
            const float c = a * bin_scale + 0.5f;  // in [0.5, bins + 0.5]
            int b0 = static_cast<int>(c) - 1;       // floor(c) − 1: bin centres at (b + 0.5)
            const float f = c - 1.0f - b0;
            int b1 = b0 + 1;
            if (b0 < 0) b0 += bins;
            if (b1 >= bins) b1 -= bins;
            vote(t.ring0, b0, t.w0 * mag * (1 - f));
            vote(t.ring0, b1, t.w0 * mag * f);
            if (t.ring1 >= 0) {
              vote(t.ring1, b0, t.w1 * mag * (1 - f));
              vote(t.ring1, b1, t.w1 * mag * f);
            }
          } else {
            const int b = std::min(bins - 1, static_cast<int>(a * bin_scale));  // hard bin
            vote(t.ring0, b, t.w0 * mag);
            if (t.ring1 >= 0) vote(t.ring1, b, t.w1 * mag);
          }
        }
        for (int j = 0; j < H * base; ++j)
          hist[base + j] = std::sqrt(cplx[2 * j] * cplx[2 * j] + cplx[2 * j + 1] * cplx[2 * j + 1]);
      }
      float* row = out.ptr<float>(i);
      std::copy(hist.begin(), hist.end(), row);
      normalise(row, base, static_cast<float>(o.clamp));
      if (H > 0) {
        normalise(row + base, H * base, static_cast<float>(o.clamp));
        const float hw = static_cast<float>(o.harmonic_weight);
        const float scale_plain = 1.0f / std::sqrt(1.0f + hw * hw), scale_h = hw * scale_plain;
        for (int j = 0; j < base; ++j) row[j] *= scale_plain;
        for (int j = base; j < dim; ++j) row[j] *= scale_h;
      }
    }
  });
  if (o.quantise) {
    cv::Mat q;
    out.convertTo(q, CV_8U, 512.0);  // saturating round
    return q;
  }
  return out;
}

}  // namespace vinav
