#include "apps/cli/commands.h"
#include "git_revision.h"

namespace sandbridge::apps {

std::string version_string() {
  return std::string("sandbridge ") + SANDBRIDGE_VERSION + " (git " + SANDBRIDGE_GIT_REVISION + ")";
}

}  // namespace sandbridge::apps
