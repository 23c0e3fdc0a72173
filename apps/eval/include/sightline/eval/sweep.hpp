#pragma once
/// @file
/// `sightline eval --sweep`: an experiment run at every combination of a few parameter values
/// (lambda, epsilon, merge, psi_max), each combination an ordinary evaluation in its own
/// folder, and one table of them all (sweep.md and sweep.csv). Under mpirun each combination
/// is shared among the ranks like a single evaluation.

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sightline/eval/evaluation.hpp"
#include "sightline/files/experiment.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/enum_names.hpp"

namespace sightline::apps {

/// The experiment parameters a sweep can vary.
enum class SweepParameter {
  lambda,   ///< visibility.lambda: the weight's mix of penalty and length, in [0, 1)
  epsilon,  ///< visibility.epsilon [m]
  merge,    ///< visibility.merge
  psi_max,  ///< the dynamic planner's bound [m]
};
inline constexpr std::pair<SweepParameter, const char*> kSweepParameterNames[] = {
    {SweepParameter::lambda, "lambda"},
    {SweepParameter::epsilon, "epsilon"},
    {SweepParameter::merge, "merge"},
    {SweepParameter::psi_max, "psi_max"}};
constexpr const auto& enum_names(SweepParameter) { return kSweepParameterNames; }

/// One parameter and the values it takes.
struct SweepAxis {
  SweepParameter parameter = SweepParameter::lambda;
  std::vector<double> values;
};

/// One combination: a value per axis, in the axes' order.
struct SweepPoint {
  std::vector<std::pair<SweepParameter, double>> values;
  /// Its output folder's name, e.g. "lambda-0.9_epsilon-0.005" (values as %.17g would be
  /// unreadable: the shortest text that reads back as the value).
  [[nodiscard]] std::string folder() const;
};

/// Parses "NAME=V1,V2,..." (NAME one of lambda, epsilon, merge, psi_max). Throws InputError
/// naming `option` for an unknown name, a value that is not a number, or one out of range.
[[nodiscard]] SweepAxis parse_sweep_axis(std::string_view text, std::string_view option);

/// Every combination of the axes' values, the first axis varying slowest. Throws InputError
/// when an axis is given twice.
[[nodiscard]] std::vector<SweepPoint> sweep_points(const std::vector<SweepAxis>& axes);

/// The experiment with the point's values set.
[[nodiscard]] Experiment with_values(Experiment experiment, const SweepPoint& point);

/// One row of the table: an experiment at one point.
struct SweepRow {
  std::string experiment;
  SweepPoint point;
  std::filesystem::path folder;  ///< its report folder, relative to the table's
  EvaluationResult result;
};

/// Stages sweep.md (one markdown table) and sweep.csv (the same figures, one row per trial)
/// into `dir`.
void write_sweep_table(const std::filesystem::path& dir, const std::vector<SweepRow>& rows,
                       OutputTransaction& outputs);

}  // namespace sightline::apps
