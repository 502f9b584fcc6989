#pragma once
// Versioned text files (model files): the first line is "MAGIC VERSION".
#include <istream>
#include <string>

#include "terramap/core/error.hpp"

namespace terramap {

/// Reads "MAGIC VERSION" and the rest of that line from `in`. Throws Error("not a terramap
/// <what> (first word should be 'MAGIC')"), "<what>: missing format version" or
/// "<what> format version N, this build reads V".
inline void readVersionLine(std::istream& in, const std::string& magic, int version,
                            const std::string& what) {
  std::string word;
  int v = 0;
  if (!(in >> word) || word != magic)
    throw Error("not a terramap " + what + " (first word should be '" + magic + "')");
  if (!(in >> v)) throw Error(what + ": missing format version");
  if (v != version)
    throw Error(what + " format version " + std::to_string(v) + ", this build reads " + std::to_string(version));
  std::string rest;
  std::getline(in, rest);
}

}  // namespace terramap
