// Rotation-invariant ring descriptors without orientation assignment: the paper's sorted ring and radial rings.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vinav/frontend/dog_detector.h"

namespace vinav {

enum class RingVariant {
  /// The paper as written: disc of radius 8 px on the pyramid's first Gaussian, 8 rings × 8 absolute-orientation
  /// bins (hard), weight |∇I|·exp(−r²/2a²) (eq. 9, a = radius/2), each ring's bins sorted large to small.
  kPaper,
  /// RIFT-style: each gradient's orientation is taken relative to the radial direction keypoint → pixel;
  /// radius = radius_sigmas · σ, gradients from the keypoint's pyramid level, soft angle binning.
  kRadial,
};

bool parse_ring_variant(const std::string& name, RingVariant* out);  ///< "paper", "radial"
std::string to_string(RingVariant variant);
/// The variants' names, from the one table parse_ring_variant and to_string use.
std::vector<std::string> ring_variant_names();

struct RingDescriptorOptions {
  RingVariant variant = RingVariant::kRadial;
  int rings = 4;                 ///< concentric rings (paper: 8)
  int angle_bins = 16;           ///< orientation bins per ring (paper: 8); rings·angle_bins = dimension
  double radius_px = 8.0;        ///< kPaper: fixed disc radius in input pixels
  double radius_sigmas = 20.0;   ///< kRadial: disc radius in units of the keypoint's σ (measured: 20 > 16 > 12 > 10)
  bool equal_area_rings = false; ///< ring edges at R·sqrt(i/n) instead of R·i/n
  bool soft_rings = true;        ///< kRadial: linear interpolation between neighbouring rings
  bool soft_angles = true;       ///< kRadial: linear interpolation between neighbouring angle bins
  double weight_sigma = 0.5;     ///< Gaussian weight σ_w = weight_sigma · radius (paper eq. 9 with a = R/2)
  int samples = 35;              ///< kRadial: the disc is sampled on a samples × samples grid (bilinear)
  bool polar_sampling = false;   ///< kRadial: sample on a polar grid (samples/2 radii × 2·samples angles) instead
  /// kRadial: angular harmonics kept per (ring, bin). 0 = the plain ring histogram. h > 0 adds, for f = 1 … h,
  /// |Σ w·|∇I|·e^{−i f φ}| over each (ring, bin), φ = position angle of the sample around the keypoint: the modulus
  /// of the angular Fourier coefficient is rotation invariant but keeps how the energy is spread around the ring.
  int harmonics = 0;
  double harmonic_weight = 1.0;  ///< weight of the harmonic block against the plain block after each is normalised
  double clamp = 0.2;            ///< SIFT normalisation: L2, clamp at this, L2 again (per block)
  /// Store each component in 8 bits (round(512 · value), saturated at 255: SIFT's own scaling) instead of a float:
  /// a quarter of the memory and faster matching; distances are then 512 times larger (ratio tests do not care).
  bool quantise = false;
  int dimension() const { return rings * angle_bins * (1 + harmonics); }
  bool IsValid(std::string* error) const;
};

/// Ready option sets: the paper's (8 × 8, r = 8 px, sorted) and the radial variants measured in the accuracy run.
RingDescriptorOptions paper_ring_options();
RingDescriptorOptions radial_ring_options();  ///< 4 rings × 16 bins, R = 20σ, 35 × 35 samples, soft in ring and angle

/// Scratch memory of describe_rings (the gradient images of the pyramid levels sampled), kept by a caller across
/// frames so that nothing image-sized is allocated per frame.
struct RingWorkspace {
  std::vector<cv::Mat> gradients;
};

/// Describes keypoints found on `scale_space` (CV_32F, or CV_8U when options.quantise; one row per keypoint,
/// rows·dimension). Keypoints whose disc
/// falls outside the level still get a row (samples outside count as zero gradient); an all-zero row stays zero.
cv::Mat describe_rings(const ScaleSpace& scale_space, const std::vector<DogKeypoint>& keypoints,
                       const RingDescriptorOptions& options, RingWorkspace* workspace = nullptr);

}  // namespace vinav
