#include "data/hdf5_util.hpp"

#include "core/error.hpp"

namespace efference::data::h5 {

namespace {
// HDF5 1.10 cannot close a file whose flush failed (disk full): the file stays half-open
// ("slist already enabled?" on every later close), and the library's own cleanup at exit
// then crashes on it (SIGSEGV in H5F__close_cb), turning exit 74 into 139. Every file this
// program writes is closed, and its close checked, before it is renamed into place, so that
// cleanup has nothing to save: it is switched off. It must be before the library's first
// call, hence at static initialisation.
[[maybe_unused]] const bool kNoAtexit = H5dont_atexit() >= 0;
}  // namespace

void silence_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

hid_t check(hid_t id, Kind kind, const std::string& file, const std::string& object,
            const std::string& what) {
  if (id >= 0) return id;
  const std::string msg = file + ": " + object + ": " + what;
  if (kind == Kind::Io) throw IoError(msg);
  throw InputError(msg);
}

void check_rc(herr_t rc, Kind kind, const std::string& file, const std::string& object,
              const std::string& what) {
  check(rc < 0 ? H5I_INVALID_HID : 0, kind, file, object, what);
}

Handle vlen_string_type() {
  Handle t = datatype(H5Tcopy(H5T_C_S1));
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

}  // namespace efference::data::h5
