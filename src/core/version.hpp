#pragma once
// Provenance recorded in every output file: code revision and library versions.
#include <string>

namespace efference {

std::string git_revision();       // short hash, "-dirty" if the tree had local changes
std::string efference_version();  // "0.1.0+<revision>"
// "eigen 3.4.0; hdf5 1.10.8; opencv 4.6.0; ode 0.16.2; ..." for the libraries linked into
// the calling binary. Modules add their own entry with register_library_version().
std::string library_versions();
void register_library_version(const std::string& name, const std::string& version);

}  // namespace efference
