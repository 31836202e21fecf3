// Internal to the experiment report: results per scenario/front end/estimator, mean and spread over seeds.
#include "experiment_tables.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace vinav::report {

MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  if (s.n > 1) {
    double q = 0;
    for (double x : v) q += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(q / (s.n - 1));
  }
  return s;
}

std::string format_mean_sd(const MeanSd& s, int precision) {
  if (s.n == 0) return "–";
  if (s.n == 1) return fmt::format("{:.{}f}", s.mean, precision);
  return fmt::format("{:.{}f} ± {:.{}f}", s.mean, precision, s.sd, precision);
}

std::vector<const nlohmann::json*> sim_results(const MergedOutcomes& m, const std::string& scenario) {
  std::vector<const JobOutcome*> jobs;
  for (const JobOutcome& o : m.outcomes)
    if (o.ok && o.job.kind == "sim" && o.job.scenario == scenario) jobs.push_back(&o);
  std::sort(jobs.begin(), jobs.end(), [](const JobOutcome* a, const JobOutcome* b) { return a->job.seed < b->job.seed; });
  std::vector<const nlohmann::json*> out;
  for (const JobOutcome* o : jobs) out.push_back(&o->result);
  return out;
}

const nlohmann::json* job_result(const MergedOutcomes& m, const std::string& id) {
  for (const JobOutcome& o : m.outcomes)
    if (o.job.id == id && o.ok) return &o.result;
  return nullptr;
}

const nlohmann::json* estimator_result(const nlohmann::json& r, const std::string& frontend, const std::string& name) {
  if (!r.contains("frontends") || !r["frontends"].contains(frontend)) return nullptr;
  const nlohmann::json& e = r["frontends"][frontend]["estimators"];
  if (!e.contains(name) || !e[name].value("ok", false)) return nullptr;
  return &e[name];
}

MeanSd over_seeds(const std::vector<const nlohmann::json*>& results, const std::string& frontend,
                  const std::string& name, const std::string& key) {
  std::vector<double> v;
  const size_t dot = key.find('.');
  const std::string k = key.substr(0, dot);
  for (const nlohmann::json* r : results) {
    const nlohmann::json* e = estimator_result(*r, frontend, name);
    if (!e || !e->contains(k)) continue;
    const nlohmann::json& x = dot == std::string::npos ? (*e)[k] : (*e)[k][std::stoi(key.substr(dot + 1))];
    if (x.is_number()) v.push_back(x.get<double>());
  }
  return mean_sd(v);
}

}  // namespace vinav::report
