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

/// A laterally confined column (uniaxial strain) of cells 1 x 1 x n, cross-section `width`,
/// along z from 0 to `length`, of one part "column" made of `material_toml` (a [[material]] body
/// without its header, named "m"); `extra` is appended verbatim (boundaries at z = 0, ...).
inline std::string columnDeck(const std::string& material_toml, const std::string& width,
                              const std::string& length, int n, const std::string& end_time,
                              const std::string& extra, const std::string& run_extra = "") {
  std::ostringstream d;
  d << "[run]\nend_time = \"" << end_time << "\"\n"
    << run_extra << "[[material]]\nname = \"m\"\n"
    << material_toml << "\n[[part]]\nname = \"column\"\nmaterial = \"m\"\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"column\"\nmin = [0, 0, 0]\n"
    << "max = [\"" << width << "\", \"" << width << "\", \"" << length << "\"]\n"
    << "cells = [1, 1, " << n << "]\n"
    << "[[node_set]]\nname = \"all\"\nall = true\n"
    << "[[node_set]]\nname = \"base\"\nplane = { axis = \"z\", at = 0 }\n"
    << "[[boundary]]\nnode_set = \"all\"\nfix = [\"x\", \"y\"]\n"
    << extra;
  return d.str();
}

/// One SPH particle of elastic sand (1600 kg/m^3, Poisson 0.3, part "grain") filling the cube
/// [0, size]^3, thrown at `velocity` (three quantities, TOML array body); `run_extra` goes into
/// [run] after the end time.
inline std::string oneParticleDeck(const std::string& end_time, const std::string& youngs_modulus,
                                   const std::string& size, const std::string& velocity,
                                   const std::string& run_extra = "") {
  std::ostringstream d;
  d << "[run]\nend_time = \"" << end_time << "\"\n"
    << run_extra
    << "[[material]]\nname = \"sand\"\nmodel = \"elastic\"\ndensity = \"1600 kg/m^3\"\n"
    << "youngs_modulus = \"" << youngs_modulus << "\"\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"grain\"\nmaterial = \"sand\"\n"
    << "[[particles]]\npart = \"grain\"\ngenerator = \"box\"\nmin = [0, 0, 0]\n"
    << "max = [\"" << size << "\", \"" << size << "\", \"" << size << "\"]\n"
    << "cells = [1, 1, 1]\nvelocity = [" << velocity << "]\n";
  return d.str();
}

}  // namespace ejecta::test
