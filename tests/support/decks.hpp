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

/// A soft 4 x 4 x 0.5 mm "distributor" block whose lower nodes sit at interior points of the
/// faces of a 20 x 20 x 2 mm steel plate, tied there ([[tied]] "distributor_on_plate", node set
/// "feet"), with a 100 N point load on the corner foot (node set "loaded"). Cells: the plate's
/// n x n x layers, the block's m x m x 1.
inline std::string tiedDistributorDeck(int n, int layers, int m) {
  std::ostringstream d;
  d << "[run]\nend_time = 5e-6\n"
    << "[[material]]\nname = \"steel\"\nmodel = \"elastic\"\ndensity = 7850\n"
    << "youngs_modulus = 2e11\npoisson_ratio = 0.3\n"
    << "[[material]]\nname = \"soft\"\nmodel = \"elastic\"\ndensity = 100\n"
    << "youngs_modulus = 1e6\npoisson_ratio = 0.3\n"
    << "[[part]]\nname = \"plate\"\nmaterial = \"steel\"\n"
    << "[[part]]\nname = \"distributor\"\nmaterial = \"soft\"\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"plate\"\nmin = [-0.01, -0.01, -0.002]\n"
    << "max = [0.01, 0.01, 0]\ncells = [" << n << ", " << n << ", " << layers << "]\n"
    << "[[mesh]]\ngenerator = \"box\"\npart = \"distributor\"\nmin = [-0.001375, -0.001375, 0]\n"
    << "max = [0.002625, 0.002625, 0.0005]\ncells = [" << m << ", " << m << ", 1]\n"
    << "[[node_set]]\nname = \"feet\"\npart = \"distributor\"\nplane = { axis = \"z\", at = 0 }\n"
    << "[[node_set]]\nname = \"loaded\"\npart = \"distributor\"\n"
    << "box = { min = [-0.0014, -0.0014, -0.0001], max = [-0.0013, -0.0013, 0.0001] }\n"
    << "[[tied]]\nname = \"distributor_on_plate\"\nnode_set = \"feet\"\nsurface = \"plate\"\n"
    << "[[load]]\nnode_set = \"loaded\"\nforce = [0, 0, -100]\n";
  return d.str();
}

}  // namespace ejecta::test
