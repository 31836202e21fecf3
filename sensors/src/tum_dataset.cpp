// load_tum_dataset: rgb.txt/depth.txt (associated as associate.py), groundtruth.txt, accelerometer.txt.
#include "vinav/sensors/tum_dataset.h"

#include <cmath>

#include "text_parse.h"
#include "vinav/sensors/association.h"
#include "vinav/sensors/time.h"

namespace vinav {

bool TumDatasetOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!(max_difference_s > 0.0) || !std::isfinite(max_difference_s)) return fail("max_difference_s must be > 0");
  if (!(depth_scale > 0.0) || !std::isfinite(depth_scale)) return fail("depth_scale must be > 0");
  if (width < 0 || height < 0) return fail("width and height must be >= 0 (0 = not checked)");
  return true;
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
  const std::string text = detail::read_text_file(path);
  std::vector<ImageEntry> out;
  std::vector<detail::Field> fields;
  int prev_line = 0;
  detail::for_each_line(text, [&](int line_no, std::string_view raw) {
    const std::string_view line = detail::trim(raw);
    if (line.empty() || line.front() == '#') return;
    auto bad = [&](const std::string& what) {
      if (!policy.skip_bad) throw InputError(path, line_no, what);
      skipped->add(path.string() + ":" + std::to_string(line_no) + ": " + what);
    };
    detail::split_blank(line, /*commas=*/false, &fields);
    if (fields.size() != 2) {
      bad("expected 2 fields 'timestamp filename', got " + std::to_string(fields.size()));
      return;
    }
    const std::optional<Timestamp> t = parse_seconds_to_ns(fields[0].text);
    const std::optional<double> t_s = detail::parse_double(fields[0].text);
    if (!t || !t_s) {
      bad("column 1: timestamp " + detail::quoted(fields[0].text) + " is not a decimal number of seconds");
      return;
    }
    if (!out.empty() && *t <= out.back().t) {
      bad("column 1: timestamp " + std::string(fields[0].text) +
          (*t == out.back().t ? " duplicates" : " is earlier than") + " the stamp of line " +
          std::to_string(prev_line));
      return;
    }
    ImageEntry e{*t, *t_s, root / std::string(fields[1].text)};
    std::error_code ec;
    if (!std::filesystem::is_regular_file(e.path, ec)) {
      bad("column " + std::to_string(fields[1].column) + ": image file " + e.path.string() + " not found");
      return;
    }
    prev_line = line_no;
    out.push_back(std::move(e));
  });
  return out;
}

std::vector<AccelSample> read_accelerometer(const std::filesystem::path& path, const BadRecordPolicy& policy,
                                            SkipReport* skipped) {
  const std::string text = detail::read_text_file(path);
  std::vector<AccelSample> out;
  std::vector<detail::Field> fields;
  int prev_line = 0;
  detail::for_each_line(text, [&](int line_no, std::string_view raw) {
    const std::string_view line = detail::trim(raw);
    if (line.empty() || line.front() == '#') return;
    auto bad = [&](const std::string& what) {
      if (!policy.skip_bad) throw InputError(path, line_no, what);
      skipped->add(path.string() + ":" + std::to_string(line_no) + ": " + what);
    };
    detail::split_blank(line, /*commas=*/true, &fields);
    if (fields.size() != 4) {
      bad("expected 4 fields 'timestamp ax ay az', got " + std::to_string(fields.size()));
      return;
    }
    const std::optional<Timestamp> t = parse_seconds_to_ns(fields[0].text);
    if (!t) {
      bad("column 1: timestamp " + detail::quoted(fields[0].text) + " is not a decimal number of seconds");
      return;
    }
    AccelSample s;
    s.t = *t;
    for (int k = 0; k < 3; ++k) {
      const std::optional<double> v = detail::parse_double(fields[k + 1].text);
      if (!v || !std::isfinite(*v)) {
        bad("column " + std::to_string(fields[k + 1].column) + ": " + detail::quoted(fields[k + 1].text) +
            (v ? " is not finite" : " is not a number"));
        return;
      }
      s.accel[k] = *v;
    }
    if (!out.empty() && s.t <= out.back().t) {
      bad("column 1: timestamp " + std::string(fields[0].text) +
          (s.t == out.back().t ? " duplicates" : " is earlier than") + " the stamp of line " +
          std::to_string(prev_line));
      return;
    }
    prev_line = line_no;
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
