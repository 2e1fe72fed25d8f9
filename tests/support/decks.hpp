/// \file
/// Small deck builders shared by the verification tests.
#pragma once

#include <sstream>
#include <string>

namespace ejecta::test {

/// An elastic box [0,L]^3 with n^3 cells; extra sections appended verbatim.
inline std::string elasticBoxDeck(int n, const std::string& size, const std::string& end_time,
                                  const std::string& hourglass, const std::string& extra = "") {
  std::ostringstream d;
  d << "[run]\nend_time = \"" << end_time << "\"\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = \"7850 kg/m^3\"\n"
    << "youngs_modulus = \"200 GPa\"\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"block\"\nmaterial = \"steel\"\nhourglass = " << hourglass << "\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"block\"\nmin = [0, 0, 0]\n"
    << "max = [\"" << size << "\", \"" << size << "\", \"" << size << "\"]\n"
    << "cells = [" << n << ", " << n << ", " << n << "]\n"
    << extra;
  return d.str();
}

}  // namespace ejecta::test
