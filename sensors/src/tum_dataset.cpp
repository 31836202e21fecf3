// load_tum_dataset: rgb.txt/depth.txt (associated as associate.py), groundtruth.txt, accelerometer.txt.
#include "vinav/sensors/tum_dataset.h"

#include <cmath>

#include "record_reader.h"
#include "text_parse.h"
#include "vinav/sensors/association.h"
#include "vinav/sensors/field_check.h"
#include "vinav/sensors/time.h"

namespace vinav {

bool TumDatasetOptions::IsValid(std::string* error) const {
  return FieldCheck(error)
      .number("max_difference_s", max_difference_s, Bounds::positive())
      .number("depth_scale", depth_scale, Bounds::positive())
      .integer("width", width, 0)  // 0: not checked
      .integer("height", height, 0)
      .ok();
}

namespace {

struct ImageEntry {
  Timestamp t = 0;
  double t_s = 0.0;
  std::filesystem::path path;
};

std::vector<ImageEntry> read_image_list(const std::filesystem::path& root, const std::string& name,
                                        const BadRecordPolicy& policy, SkipReport* skipped) {
  const std::filesystem::path path = root / name;
  std::vector<ImageEntry> out;
  detail::StampOrder order;
  detail::for_each_record(path, /*commas=*/false, policy, skipped, [&](int line_no, const auto& fields, auto bad) {
    if (const std::string e = detail::field_count_error(fields, 2, "timestamp filename"); !e.empty()) return bad(e);
    const std::optional<Timestamp> t = parse_seconds_to_ns(fields[0].text);
    const std::optional<double> t_s = detail::parse_double(fields[0].text);
    if (!t || !t_s) return bad(detail::bad_stamp_error(1, fields[0].text));
    if (const std::string e = order.check(*t, fields[0].text, 1); !e.empty()) return bad(e);
    ImageEntry entry{*t, *t_s, root / std::string(fields[1].text)};
    std::error_code ec;
    if (!std::filesystem::is_regular_file(entry.path, ec))
      return bad("column " + std::to_string(fields[1].column) + ": image file " + entry.path.string() + " not found");
    order.accept(*t, line_no);
    out.push_back(std::move(entry));
  });
  return out;
}

std::vector<AccelSample> read_accelerometer(const std::filesystem::path& path, const BadRecordPolicy& policy,
                                            SkipReport* skipped) {
  std::vector<AccelSample> out;
  detail::StampOrder order;
  detail::for_each_record(path, /*commas=*/true, policy, skipped, [&](int line_no, const auto& fields, auto bad) {
    if (const std::string e = detail::field_count_error(fields, 4, "timestamp ax ay az"); !e.empty()) return bad(e);
    const std::optional<Timestamp> t = parse_seconds_to_ns(fields[0].text);
    if (!t) return bad(detail::bad_stamp_error(1, fields[0].text));
    AccelSample s;
    s.t = *t;
    for (int k = 0; k < 3; ++k) {
      const std::optional<double> v = detail::parse_double(fields[k + 1].text);
      if (!v || !std::isfinite(*v))
        return bad("column " + std::to_string(fields[k + 1].column) + ": " + detail::quoted(fields[k + 1].text) +
                   (v ? " is not finite" : " is not a number"));
      s.accel[k] = *v;
    }
    if (const std::string e = order.check(s.t, fields[0].text, 1); !e.empty()) return bad(e);
    order.accept(s.t, line_no);
    out.push_back(s);
  });
  return out;
}

}  // namespace

TumDataset load_tum_dataset(const std::filesystem::path& root, const TumDatasetOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(root, 0, "invalid TumDatasetOptions: " + why);
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec)) throw InputError(root, 0, "TUM dataset folder not found");
  TumDataset ds;
  ds.root = root;
  const std::vector<ImageEntry> rgb = read_image_list(root, "rgb.txt", options.policy, &ds.skipped);
  const std::vector<ImageEntry> depth = read_image_list(root, "depth.txt", options.policy, &ds.skipped);
  std::vector<double> a, b;
  a.reserve(rgb.size());
  b.reserve(depth.size());
  for (const ImageEntry& e : rgb) a.push_back(e.t_s);
  for (const ImageEntry& e : depth) b.push_back(e.t_s);
  const auto pairs = associate_stamps(a, b, 0.0, options.max_difference_s);
  ds.frames.reserve(pairs.size());
  for (const auto& [ia, ib] : pairs) {
    RgbdFrame f;
    f.t_rgb = rgb[ia].t;
    f.t_depth = depth[ib].t;
    f.rgb_path = rgb[ia].path;
    f.depth_path = depth[ib].path;
    f.depth_scale = options.depth_scale;
    f.expected_width = options.width;
    f.expected_height = options.height;
    ds.frames.push_back(std::move(f));
  }
  ds.unpaired_rgb = static_cast<int>(rgb.size() - pairs.size());
  ds.unpaired_depth = static_cast<int>(depth.size() - pairs.size());

  const std::filesystem::path gt = root / "groundtruth.txt";
  if (std::filesystem::exists(gt, ec)) {
    TumReadOptions ro;
    ro.policy = options.policy;
    ro.tum_tool_semantics = options.groundtruth_tum_tool_semantics;
    ds.groundtruth = read_tum_trajectory(gt, ro);
    if (ds.groundtruth->skipped.skipped > 0) {
      // Merge the groundtruth reader's count into the dataset's.
      const SkipReport& s = ds.groundtruth->skipped;
      if (ds.skipped.skipped == 0) ds.skipped.first_reason = s.first_reason;
      ds.skipped.skipped += s.skipped;
    }
  }
  const std::filesystem::path acc = root / "accelerometer.txt";
  if (std::filesystem::exists(acc, ec)) ds.accelerometer = read_accelerometer(acc, options.policy, &ds.skipped);
  return ds;
}

}  // namespace vinav
