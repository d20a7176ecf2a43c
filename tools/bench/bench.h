// Shared pieces of evorec-bench: the table registry, timing and synthetic scenarios.
#pragma once
#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <chrono>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/cloud.h"
#include "fitness/backend.h"

namespace evorec::bench {

/// A table: adds its subcommand to `app` and returns the function that prints the table.
using TableRunner = std::function<int()>;
struct Table {
  std::string name;
  std::function<TableRunner(CLI::App& sub, bool& quick)> attach;
};
/// Tables linked into evorec-bench (each bench_<name>.cpp provides one Make<Name>Table()).
Table MakeFitnessTable();
Table MakeNearestTable();  ///< bench_nearest.cpp: geometry::KdTree against the old hash grid
#ifdef EVOREC_BENCH_RESIDENT
Table MakeResidentTable();  ///< bench_resident.cpp: host loop vs device loop (src/resident)
/// bench_resident_batch.cpp: many searches in one run (Engine::RunBatch) against one by one
Table MakeResidentBatchTable();
#endif
#ifdef EVOREC_BENCH_RECOGNIZE
Table MakeRecognizeTable();  ///< bench_recognize.cpp: recognition latency and success
/// bench_recognize_cpu.cpp: the CPU path, today's defaults against the fast one
Table MakeRecognizeCpuTable();
#endif

inline double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// A rigid pose as a fitness query.
inline fitness::PoseQuery Query(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, int reference) {
  fitness::PoseQuery q;
  q.reference = reference;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) q.R[3 * r + c] = static_cast<float>(R(r, c));
    q.t[r] = static_cast<float>(t[r]);
  }
  return q;
}

/// A random rotation of up to max_angle and a shift of up to max_shift.
inline void RandomPose(std::mt19937& rng, double max_angle, double max_shift, Eigen::Matrix3d& R, Eigen::Vector3d& t) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
  R = Eigen::AngleAxisd(max_angle * u(rng), axis).toRotationMatrix();
  t = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * (max_shift * u(rng));
}

/// An object-like closed bumpy surface of n points (about `size` metres across) with normals.
inline Cloud RandomObject(std::mt19937& rng, int n, double size) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(0.6, 1.4);
  Eigen::Vector3d axes(u(rng), u(rng), u(rng));
  Cloud c;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    double r = 0.5 * size * (1 + 0.1 * std::sin(4 * d.x()) * std::cos(4 * d.y()));
    c.points.push_back((r * axes.cwiseProduct(d)).cast<float>());
    c.normals.push_back(axes.cwiseInverse().cwiseProduct(d).normalized().cast<float>());
  }
  return c;
}

}  // namespace evorec::bench
