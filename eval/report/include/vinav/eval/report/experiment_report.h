// The report of `vinav experiment paper` / `merge`: report.md with the paper's Tables 1-10 beside ours (mean and
// spread over the seeds), the data behind every table (CSV/JSON), figures in the style of the paper's Figures 10-12,
// error and λ over time, and a short reading of where we agree with the paper and where not.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vinav/eval/report/experiment_jobs.h"

namespace vinav {

struct ExperimentReportOptions {
  std::filesystem::path out_dir;     ///< where report.md, tables/ and figures/ go
  std::filesystem::path tables_dir;  ///< the paper's tables (paper_tables/*.csv)
  std::string command;               ///< the command line that made the results, quoted in the report
};

/// Every table of the report as markdown, from the job results alone: the same results give the same text (no
/// timings, no paths), so slices merged together give the unsharded study's tables.
std::string experiment_tables_markdown(const MergedOutcomes& merged, const std::filesystem::path& tables_dir);

/// The control-point averages of each path (the paper's Tables 6, 8, 10 form) as plain text for the console.
std::string experiment_console_summary(const MergedOutcomes& merged, const std::filesystem::path& tables_dir);

/// Writes report.md, tables/*.csv, summary.json and figures/*.png into options.out_dir. Returns report.md's path.
std::filesystem::path write_experiment_report(const MergedOutcomes& merged, const ExperimentReportOptions& options);

}  // namespace vinav
