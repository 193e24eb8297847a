// Build-time tool: writes the FMU's modelDescription.xml, generated from the variable table.
// Further arguments are source files, listed in <SourceFiles> (the source FMU's description).
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "model_description.hpp"

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: " << argv[0] << " OUTPUT.xml [SOURCE.cpp ...]\n";
        return 2;
    }
    try {
        const std::vector<std::string> sources(argv + 2, argv + argc);
        const std::string xml = spinflight::fmu::model_description_xml(sources);
        std::ofstream out(argv[1], std::ios::binary);
        out << xml;
        if (!out) {
            std::cerr << "cannot write " << argv[1] << "\n";
            return 1;
        }
    } catch (const std::exception& e) {
        std::cerr << "modelDescription.xml: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
