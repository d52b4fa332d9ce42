#include "bridge/scenes/scene.h"

namespace sandbridge::bridge {

std::vector<Scene> all_scenes() {
  std::vector<Scene> scenes;
  for (auto family : {analytic_scenes, dem_scenes, fem_scenes, sdp_scenes})
    for (auto& scene : family())
      scenes.push_back(std::move(scene));
  return scenes;
}

}  // namespace sandbridge::bridge
