// Difference-of-Gaussians keypoint detector on float images; keeps the Gaussian pyramid for the descriptors.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vinav {

struct DogDetectorOptions {
  int octaves = 0;                   ///< 0 = as many as fit (smallest side of the top octave ≥ 2·border + 8)
  int layers_per_octave = 3;         ///< DoG layers searched per octave (SIFT's s); s + 3 Gaussians are built
  double sigma = 0.8;                ///< blur of the first Gaussian of each octave, in that octave's pixels; 0.8 reaches
                                     ///< the fine scales SIFT gets by upsampling, at a quarter of the pixels (SIFT: 1.6)
  double assumed_blur = 0.5;         ///< blur already present in the input image, pixels
  bool upsample = false;             ///< add an octave at twice the resolution (SIFT's default; slower)
  double contrast_threshold = 0.025; ///< |D(x̂)| ≥ contrast_threshold / layers_per_octave (image in [0, 1]; SIFT: 0.04)
  double edge_threshold = 10.0;      ///< principal-curvature ratio r: keep tr²/det < (r + 1)²/r
  int refine_iterations = 5;         ///< 3-D quadratic (x, y, scale) refinement steps
  int border = 5;                    ///< no extrema closer than this to an octave's border, octave pixels
  int max_keypoints = 3000;          ///< strongest |D| kept (after bucketing); 0 = unlimited
  int grid_cols = 8, grid_rows = 6;  ///< bucketing: each cell keeps at most ceil(max_keypoints / cells) first;
                                     ///< the remaining budget is then filled by response; 0 = no bucketing
  bool IsValid(std::string* error) const;
};

/// Gaussian and DoG pyramids. gaussian[o][i] has blur sigma·2^(i/s) in octave-o pixels (i = 0 … s + 2),
/// dog[o][i] = gaussian[o][i + 1] − gaussian[o][i]. Octave o has scale 2^(o + first_octave) relative to the input.
struct ScaleSpace {
  std::vector<std::vector<cv::Mat>> gaussian, dog;  ///< CV_32F
  int first_octave = 0;                             ///< −1 when upsampled
  int layers_per_octave = 3;
  double sigma = 1.6;
  /// Scale factor from octave-o pixels to input pixels.
  double octave_scale(int o) const { return o + first_octave >= 0 ? double(1 << (o + first_octave)) : 0.5; }
  bool empty() const { return gaussian.empty(); }
};

/// Builds the pyramid (separable blur, incremental sigmas, TBB-parallel over rows).
ScaleSpace build_scale_space(const cv::Mat& image_f32, const DogDetectorOptions& options);
/// The same into *out, writing into its images where their size and type match: a caller that keeps one ScaleSpace
/// across frames of one size allocates (and page-faults) nothing per frame. Images shared with *out are overwritten.
void build_scale_space(const cv::Mat& image_f32, const DogDetectorOptions& options, ScaleSpace* out);

/// A detected extremum. Packed into cv::KeyPoint as: pt (input pixels), size = 2·σ (σ in input pixels, as OpenCV
/// SIFT), response = |D(x̂)|, octave = o | (layer << 8), class_id = -1, angle = -1 (no orientation).
struct DogKeypoint {
  float x = 0, y = 0;     ///< input-image pixels
  float sigma = 0;        ///< blur scale in input pixels
  float response = 0;     ///< |D(x̂)| of the refined extremum
  int octave = 0;         ///< index into ScaleSpace::gaussian
  int layer = 0;          ///< DoG layer (1 … s) of the extremum
  float layer_offset = 0; ///< sub-layer offset in [−0.5, 0.5]
};

class DogDetector {
 public:
  explicit DogDetector(const DogDetectorOptions& options = {});  ///< throws std::invalid_argument when !IsValid
  /// Detects on a CV_32F single-channel image (values nominally in [0, 1]). A constant image gives none.
  /// The pyramid is returned in *scale_space when non-null (the descriptors sample it); its images are reused.
  std::vector<DogKeypoint> detect(const cv::Mat& image_f32, ScaleSpace* scale_space = nullptr) const;
  const DogDetectorOptions& options() const { return options_; }

 private:
  DogDetectorOptions options_;
};

cv::KeyPoint to_cv_keypoint(const DogKeypoint& k);

}  // namespace vinav
