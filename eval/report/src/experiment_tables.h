// Internal to the experiment report: reading the jobs' results back (per scenario, front end, estimator), mean and
// spread over seeds (the paper's small tables are read with vinav/sensors/csv_table.h).
#pragma once

#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vinav/eval/report/experiment_jobs.h"

namespace vinav::report {

/// Mean and sample standard deviation of the values given (n = how many).
struct MeanSd {
  double mean = 0, sd = 0;
  int n = 0;
};
MeanSd mean_sd(const std::vector<double>& v);
/// "0.123 ± 0.045" (precision digits), "0.123" when n = 1, "–" when n = 0.
std::string format_mean_sd(const MeanSd& s, int precision = 3);

/// The results of the successful sim jobs of a scenario, by seed.
std::vector<const nlohmann::json*> sim_results(const MergedOutcomes& m, const std::string& scenario);
/// The result of the successful job with that id (nullptr when absent or failed).
const nlohmann::json* job_result(const MergedOutcomes& m, const std::string& id);
/// results[i]["frontends"][frontend]["estimators"][name] when it exists and is ok.
const nlohmann::json* estimator_result(const nlohmann::json& sim_result, const std::string& frontend,
                                       const std::string& name);
/// A number of an estimator over the seeds: key is a top-level key ("ate_m") or "mean_abs.0" / "mean_abs.1".
MeanSd over_seeds(const std::vector<const nlohmann::json*>& results, const std::string& frontend,
                  const std::string& name, const std::string& key);


}  // namespace vinav::report
