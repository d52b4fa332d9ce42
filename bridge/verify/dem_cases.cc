#include "bridge/verify/verification.h"

namespace sandbridge::bridge {

std::vector<VerificationCase> dem_verification_cases() { return {}; }

}  // namespace sandbridge::bridge
