// Named parameter sets. Users start from one and override any value; this is the only place
// where their numbers are written down.
#pragma once

#include <string>
#include <vector>

#include "spinflight/scenario.hpp"

namespace spinflight {

struct PresetInfo {
    const char* name;
    const char* description;
};

const std::vector<PresetInfo>& presets();

// The scenario of a preset; throws InvalidParameter naming the preset and the known ones.
Scenario preset(const std::string& name);

}  // namespace spinflight
