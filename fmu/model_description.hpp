// The modelDescription.xml and the GUID, both generated from the variable table (variables.hpp)
// together with the core's parameter ranges and the `paper` preset's values.
#pragma once

#include <string>
#include <vector>

#include "variables.hpp"

namespace spinflight::fmu {

// One variable with everything the XML states about it, resolved against the core.
struct ResolvedVariable {
    const Variable* row;
    unsigned value_reference;
    std::string start;  // "" for outputs (calculated)
    std::string min, max;
};

std::vector<ResolvedVariable> resolved_variables();

// "{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}", a hash of the resolved table: any change to a
// variable, its range or its start value gives a new GUID.
std::string model_guid();

// The complete modelDescription.xml; with source files (a source FMU) both interfaces list them
// in <SourceFiles>.
std::string model_description_xml(const std::vector<std::string>& source_files = {});

// Shortest decimal text that reads back as the same double.
std::string format_real(double value);

}  // namespace spinflight::fmu
