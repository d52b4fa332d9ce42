#pragma once
// The calibration scene's row of the scenes table, and how `sandbridge calibrate` prints its
// comparison with the targets.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bridge/scenes/scene.h"

namespace sandbridge::bridge {

/// The scene name `sandbridge calibrate` requires in its case file.
inline const char* calibration_scene_name() {
  return "dem-calibration";
}

/// The target / obtained / relative difference table of a calibration's summary results.
std::string calibration_table(const nlohmann::json& results);

}  // namespace sandbridge::bridge
