#include "bridge/scenes/scene.h"

namespace sandbridge::bridge {

std::vector<Scene> dem_scenes() {
  return {};
}

}  // namespace sandbridge::bridge
