// Colour invariants (paper eq. 8): values on known pixels, channel images, bad input.
#include "vinav/frontend/colour_invariant.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vinav {
namespace {

TEST(ColourInvariant, KnownPixels) {
  // White: E = 0.06 + 0.63 + 0.27, Eλ = 0.30 + 0.04 − 0.35, Eλλ = 0.34 − 0.60 + 0.17.
  ColourInvariants w = colour_invariants(1, 1, 1, 0.0f);
  EXPECT_NEAR(w.e, 0.96f, 1e-6f);
  EXPECT_NEAR(w.e_lambda, -0.01f, 1e-6f);
  EXPECT_NEAR(w.e_lambda_lambda, -0.09f, 1e-6f);
  EXPECT_NEAR(w.h, std::atan2(-0.01f, -0.09f), 1e-6f);
  EXPECT_NEAR(w.c_lambda, -0.01f / 0.96f, 1e-6f);
  // Pure red, green, blue pick out the matrix columns.
  ColourInvariants r = colour_invariants(1, 0, 0, 0.1f);
  EXPECT_NEAR(r.e, 0.06f, 1e-6f);
  EXPECT_NEAR(r.e_lambda, 0.30f, 1e-6f);
  EXPECT_NEAR(r.e_lambda_lambda, 0.34f, 1e-6f);
  EXPECT_NEAR(r.c_lambda, 0.30f / 0.16f, 1e-6f);
  ColourInvariants g = colour_invariants(0, 1, 0);
  EXPECT_NEAR(g.e_lambda_lambda, -0.60f, 1e-6f);
  ColourInvariants b = colour_invariants(0, 0, 1);
  EXPECT_NEAR(b.e_lambda, -0.35f, 1e-6f);
  EXPECT_NEAR(b.h, std::atan2(-0.35f, 0.17f), 1e-6f);
  // Black: no NaN, H = atan2(0, 0) = 0.
  ColourInvariants k = colour_invariants(0, 0, 0);
  EXPECT_EQ(k.h, 0.0f);
  EXPECT_EQ(k.c_lambda, 0.0f);
}

TEST(ColourInvariant, ChannelImagesAgreeWithThePixelFormula) {
  cv::Mat bgr(2, 3, CV_8UC3);
  const cv::Vec3b px[6] = {{0, 0, 0}, {255, 255, 255}, {0, 0, 255}, {0, 255, 0}, {255, 0, 0}, {30, 90, 200}};
  for (int i = 0; i < 6; ++i) bgr.at<cv::Vec3b>(i / 3, i % 3) = px[i];
  ColourInvariantOptions o;
  for (ColourChannel c : {ColourChannel::kGrey, ColourChannel::kE, ColourChannel::kH, ColourChannel::kCLambda}) {
    o.channel = c;
    const cv::Mat f = colour_channel_image(bgr, o);
    ASSERT_EQ(f.type(), CV_32FC1);
    ASSERT_EQ(f.size(), bgr.size());
    for (int i = 0; i < 6; ++i) {
      const float B = px[i][0] / 255.0f, G = px[i][1] / 255.0f, R = px[i][2] / 255.0f;
      const ColourInvariants ci = colour_invariants(R, G, B, o.c_lambda_epsilon);
      float want = 0;
      switch (c) {
        case ColourChannel::kGrey: want = 0.299f * R + 0.587f * G + 0.114f * B; break;
        case ColourChannel::kE: want = ci.e; break;
        case ColourChannel::kH: want = (ci.h + 3.14159265f) / (2 * 3.14159265f); break;
        case ColourChannel::kCLambda: want = std::min(1.0f, std::max(0.0f, 0.5f + 0.5f * ci.c_lambda)); break;
      }
      EXPECT_NEAR(f.at<float>(i / 3, i % 3), want, 1e-5f) << to_string(c) << " pixel " << i;
      EXPECT_TRUE(std::isfinite(f.at<float>(i / 3, i % 3)));
    }
  }
}

TEST(ColourInvariant, IntoAnImageReusesItsMemoryAndMatchesTheReturnedImage) {
  cv::Mat bgr(3, 5, CV_8UC3);
  cv::randu(bgr, 0, 256);  // cv::theRNG's fixed default seed
  cv::Mat out(3, 5, CV_32F, cv::Scalar(-1));
  const uchar* memory = out.data;
  colour_channel_image(bgr, {}, out);
  EXPECT_EQ(out.data, memory);
  EXPECT_EQ(cv::norm(out, colour_channel_image(bgr), cv::NORM_INF), 0.0);
  colour_channel_image(cv::Mat(), {}, out);  // empty in, empty out
  EXPECT_TRUE(out.empty());
}

TEST(ColourInvariant, GreyInputEmptyInputAndBadInput) {
  cv::Mat grey(4, 4, CV_8UC1, cv::Scalar(51));
  ColourInvariantOptions o;
  o.channel = ColourChannel::kH;
  const cv::Mat f = colour_channel_image(grey, o);
  EXPECT_NEAR(f.at<float>(2, 2), 0.2f, 1e-6f);  // a grey image has no colour: returned as grey
  EXPECT_TRUE(colour_channel_image(cv::Mat(), o).empty());
  EXPECT_THROW(colour_channel_image(cv::Mat(4, 4, CV_32FC3, cv::Scalar(0)), o), std::invalid_argument);
  o.c_lambda_epsilon = 0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("epsilon"), std::string::npos);
}

TEST(ColourInvariant, ParseNames) {
  ColourChannel c;
  for (ColourChannel want : {ColourChannel::kGrey, ColourChannel::kE, ColourChannel::kH, ColourChannel::kCLambda}) {
    ASSERT_TRUE(parse_colour_channel(to_string(want), &c));
    EXPECT_EQ(c, want);
  }
  EXPECT_FALSE(parse_colour_channel("hue", &c));
}

}  // namespace
}  // namespace vinav
