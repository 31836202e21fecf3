// Tests of the run-time check of the VO's covariance by the frames' second differences: the ratio of the seen to the
// predicted error variance on synthetic frames with a known error, and what gives no sample.
#include "vinav/frontend/frame_jitter.h"

#include <gtest/gtest.h>

#include <random>

namespace vinav {
namespace {

/// Frames 33 ms apart on keyframe 3, moving smoothly, each with white position error σ_true per axis, told σ_model.
void feed(FrameJitter* j, int frames, double sigma_true, double sigma_model, unsigned seed, Timestamp dt_ns = 33'333'333,
          int keyframe = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  for (int i = 0; i < frames; ++i) {
    const double t = i * dt_ns * 1e-9;
    ChainLink l;
    l.keyframe = keyframe;
    l.T_kf_c.p = Vec3(0.3 * t, 0.1 * std::sin(t), 0.02 * t * t) + sigma_true * Vec3(n01(rng), n01(rng), n01(rng));
    l.cov_kf_c = Mat6::Identity() * (sigma_model * sigma_model);
    j->add(static_cast<Timestamp>(i) * dt_ns, l);
  }
}

TEST(FrameJitter, RatioIsTheSeenOverThePredictedVariance) {
  FrameJitter::Options o;
  o.window = 2000;
  FrameJitter right(o, 0.0), small(o, 0.0);
  feed(&right, 1500, 2e-3, 2e-3, 1);
  feed(&small, 1500, 8e-3, 2e-3, 2);  // the covariance says a quarter of the σ: 16× the variance
  EXPECT_NEAR(right.ratio(), 1.0, 0.12);
  EXPECT_EQ(right.scale(), 1.0);  // below min_ratio: left alone
  EXPECT_NEAR(small.ratio(), 16.0, 16.0 * 0.12);
  EXPECT_EQ(small.scale(), small.ratio());
  // The keyframe's shared fraction f: the prediction is (1 − f)·6σ², so the same frames read (1 − f)⁻¹ larger.
  FrameJitter shared(o, 0.5);
  feed(&shared, 1500, 2e-3, 2e-3, 1);
  EXPECT_NEAR(shared.ratio(), 2.0, 0.25);
}

TEST(FrameJitter, NoSampleAcrossKeyframesGapsOrSlowFrames) {
  FrameJitter::Options o;
  FrameJitter slow(o, 0.0), off(FrameJitter::Options{0.0}, 0.0);
  feed(&slow, 200, 8e-3, 2e-3, 3, 100'000'000);  // 10 Hz: the motion is not smooth over three frames
  EXPECT_EQ(slow.samples(), 0);
  EXPECT_EQ(slow.ratio(), 1.0);
  feed(&off, 200, 8e-3, 2e-3, 3);
  EXPECT_GT(off.ratio(), 8.0);
  EXPECT_EQ(off.scale(), 1.0);  // min_ratio 0: never applied
  // A new keyframe or a broken sequence restarts the triple.
  FrameJitter j(o, 0.0);
  ChainLink l;
  l.keyframe = 1;
  j.add(0, l);
  j.add(33'000'000, l);
  l.keyframe = 2;
  j.add(66'000'000, l);
  j.add(99'000'000, l);
  EXPECT_EQ(j.samples(), 0);
  j.break_sequence();
  j.add(132'000'000, l);
  EXPECT_EQ(j.samples(), 0);
  l.cov_kf_c = Mat6::Identity() * 1e-6;
  j.add(165'000'000, l);
  j.add(198'000'000, l);
  EXPECT_EQ(j.samples(), 1);
}

}  // namespace
}  // namespace vinav
