// Test helper: the web map of the 2-D SLAM simulator from tests/data/slam2d (copied from ../shared/data/bailey_slam).
#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_utils.h"
#include "vinav/estimation/slam2d/simulator.h"

namespace vinav::test {

inline std::vector<slam2d::Point2> read_xy_csv(const std::string& name) {
  const auto path = data_path("slam2d/" + name);
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  std::string line;
  std::getline(in, line);  // header x,y
  std::vector<slam2d::Point2> out;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream s(line);
    double x, y;
    char comma;
    if (!(s >> x >> comma >> y)) throw std::runtime_error("bad line in " + path.string() + ": " + line);
    out.emplace_back(x, y);
  }
  return out;
}

inline slam2d::World web_map() {
  slam2d::World w;
  w.landmarks = read_xy_csv("landmarks.csv");
  w.waypoints = read_xy_csv("waypoints.csv");
  return w;
}

}  // namespace vinav::test
