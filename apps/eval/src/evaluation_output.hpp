#pragma once
// Internal to sightline eval: the scene from scans, the pictures and the report files.

#include <filesystem>
#include <vector>

#include "sightline/eval/evaluation.hpp"
#include "sightline/files/experiment.hpp"
#include "sightline/geometry/atomic_file.hpp"
#include "sightline/geometry/occlusion_boundary.hpp"
#include "sightline/geometry/scene.hpp"
#include "sightline/planning/roadmap.hpp"
#include "sightline/planning/robot_model.hpp"

namespace sightline::apps {

/// The occluders perception reconstructs from recorded scans (poses from their VIEWPOINTs).
[[nodiscard]] std::vector<geometry::Occluder> occluders_from_scans(
    const std::vector<std::filesystem::path>& scans, const Experiment::Perception& options,
    const CancelHook& cancelled);

/// What the pictures of one trial are drawn from.
struct PictureInputs {
  const Experiment& experiment;
  const planning::RobotModel& robot;
  const planning::Roadmap& roadmap;
  const std::vector<geometry::Occluder>& occluders;
  const std::vector<geometry::Occluder>& obstacles;
  const geometry::OcclusionBoundary& boundary;
};

/// Draws the top-down plot and the sensor's frames for the first few queries of a trial into
/// `folder` (what becomes out_dir/pictures/), listing them in trial.pictures.
void draw_trial_pictures(TrialResult& trial, const PictureInputs& in,
                         const EvaluationOptions& options, const std::filesystem::path& folder);

/// Stages report.md and results.json for out_dir in `outputs`, listing every file in
/// result.outputs.
void write_outputs(EvaluationResult& result, const EvaluationOptions& options,
                   OutputTransaction& outputs);

}  // namespace sightline::apps
