#include "bridge/scenes/scene.h"

namespace sandbridge::bridge {

std::vector<Scene> fem_scenes() { return {}; }

}  // namespace sandbridge::bridge
