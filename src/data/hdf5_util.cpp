#include "data/hdf5_util.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>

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

namespace {

// What HDF5's error stack says about the call that just failed: a chunk whose Fletcher32
// checksum did not match, memory that could not be allocated, or a system call's errno (the
// sec2 driver records "errno = N" in its message).
struct Cause {
  bool checksum = false, memory = false;
  int err = 0;
};

herr_t collect_cause(unsigned /*n*/, const H5E_error2_t* e, void* data) {
  auto* c = static_cast<Cause*>(data);
  if (e->desc != nullptr && std::strstr(e->desc, "Fletcher32") != nullptr) c->checksum = true;
  if (e->maj_num == H5E_RESOURCE && (e->min_num == H5E_CANTALLOC || e->min_num == H5E_NOSPACE))
    c->memory = true;
  if (const char* p = e->desc != nullptr ? std::strstr(e->desc, "errno = ") : nullptr)
    c->err = static_cast<int>(std::strtol(p + 8, nullptr, 10));
  return 0;
}

}  // namespace

hid_t check(hid_t id, Kind kind, const std::string& file, const std::string& object,
            const std::string& what) {
  if (id >= 0) return id;
  const std::string msg = file + ": " + object + ": " + what;
  Cause c;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_cause, &c);
  // Running out of memory or descriptors is not a damaged file: the file is not to be deleted.
  if (c.memory || c.err == ENOMEM) throw ResourceError(msg + ": out of memory");
  if (c.err == EMFILE || c.err == ENFILE || c.err == ENOSPC || c.err == EDQUOT)
    throw_system_error(msg, c.err);
  if (c.checksum)
    throw InputError(msg +
                     ": its checksum does not match (the file was changed after it was "
                     "written); delete it to regenerate");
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
