// SPDX-License-Identifier: BSD-3-Clause
// Shared by the fuzz targets: a check that survives NDEBUG and reads a shipped scenario.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#define EHS_FUZZ_CHECK(cond, ...)                                        \
  do {                                                                   \
    if (!(cond)) {                                                       \
      std::fprintf(stderr, "fuzz check failed: %s: ", #cond);            \
      std::fprintf(stderr, __VA_ARGS__);                                 \
      std::fprintf(stderr, "\n");                                        \
      std::abort();                                                      \
    }                                                                    \
  } while (0)

namespace ehs::fuzz {

inline std::string read_source_file(const std::string& relative) {
  std::ifstream in(std::string(EHS_SOURCE_DIR) + "/" + relative, std::ios::binary);
  EHS_FUZZ_CHECK(static_cast<bool>(in), "cannot read %s", relative.c_str());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace ehs::fuzz
