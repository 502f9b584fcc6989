#pragma once
// Where a model named on the command line or in a Python call is: a file, or a shipped model's
// name (vehicle, airborne) in a data folder's models/. One rule for the CLI (apps/common.cpp,
// whose data folder is found from the executable) and the Python module (from its own location).
#include <string>

namespace terramap::io {

/// `value` when it is a model file; else, for a bare name, data_dir/models/<value>.model. Throws
/// FileError naming what is missing: the file (a path, or a name that is no shipped model) or the
/// data folder (a wrong TERRAMAP_DATA, an incomplete install), and Error for an empty value.
/// `data_dir_origin` says where data_dir came from, for that message ("TERRAMAP_DATA").
std::string resolveModelPath(const std::string& value, const std::string& data_dir,
                             const std::string& data_dir_origin = "the installed share/terramap");

}  // namespace terramap::io
