/// \file
/// House rules for kernels/ that a compiler may not catch on every machine (nvcc catches the
/// rest where it exists): no std::vector, no virtual functions, no exceptions, no I/O.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "tests/support/test_support.hpp"

namespace {

TEST(KernelLint, KernelsUseOnlyDevicePortableConstructs) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(ejecta::test::sourceDir()) / "kernels";
  ASSERT_TRUE(fs::exists(root)) << root;
  const std::regex banned(
      R"(std::vector|std::string|std::map|\bvirtual\b|\bthrow\b|\btry\b|\bnew\b|\bdelete\b|)"
      R"(std::cout|std::cerr|printf|#include <(iostream|fstream|vector|string|map)>)");
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.path().extension() != ".hpp") continue;
    ++files;
    std::ifstream in(entry.path());
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      const std::string code = line.substr(0, line.find("//"));
      EXPECT_FALSE(std::regex_search(code, banned)) << entry.path() << ":" << n << ": " << line;
    }
  }
  EXPECT_GT(files, 5);
}

}  // namespace
