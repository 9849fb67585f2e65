# FindSuiteSparse: SuiteSparse from a distribution's -dev package that ships no CMake
# config (Debian 12's libsuitesparse-dev 5.12 installs only headers under
# include/suitesparse and the libraries).
#
#   find_package(SuiteSparse [version] [REQUIRED] [COMPONENTS CHOLMOD ...])
#
# Components: SuiteSparse_config, AMD, CAMD, COLAMD, CCOLAMD, CHOLMOD (the default is
# CHOLMOD). A component pulls in the ones it depends on. Each found component becomes an
# imported target SuiteSparse::<name> whose include directory is the one holding the
# SuiteSparse headers (they include each other without a "suitesparse/" prefix).
#
# Sets SuiteSparse_FOUND, SuiteSparse_<C>_FOUND, SuiteSparse_VERSION (from
# SuiteSparse_config.h) and SuiteSparse_CHOLMOD_VERSION (from cholmod's headers).
#
# The shared libraries record their own dependencies (BLAS, LAPACK, METIS), so the
# targets name only the SuiteSparse libraries a caller's code may use directly.
#
# SuiteSparse 7 ships its own CMake config with the same target names; a target that
# already exists is left alone.

include(FindPackageHandleStandardArgs)

set(_ss_all SuiteSparse_config AMD CAMD COLAMD CCOLAMD CHOLMOD)
# What each component needs (its headers include these, and a static link needs them).
set(_ss_deps_SuiteSparse_config "")
set(_ss_deps_AMD SuiteSparse_config)
set(_ss_deps_CAMD SuiteSparse_config)
set(_ss_deps_COLAMD SuiteSparse_config)
set(_ss_deps_CCOLAMD SuiteSparse_config)
set(_ss_deps_CHOLMOD SuiteSparse_config AMD CAMD COLAMD CCOLAMD)
set(_ss_header_SuiteSparse_config SuiteSparse_config.h)
set(_ss_header_AMD amd.h)
set(_ss_header_CAMD camd.h)
set(_ss_header_COLAMD colamd.h)
set(_ss_header_CCOLAMD ccolamd.h)
set(_ss_header_CHOLMOD cholmod.h)
set(_ss_lib_SuiteSparse_config suitesparseconfig)
set(_ss_lib_AMD amd)
set(_ss_lib_CAMD camd)
set(_ss_lib_COLAMD colamd)
set(_ss_lib_CCOLAMD ccolamd)
set(_ss_lib_CHOLMOD cholmod)

if(NOT SuiteSparse_FIND_COMPONENTS)
  set(SuiteSparse_FIND_COMPONENTS CHOLMOD)
  set(SuiteSparse_FIND_REQUIRED_CHOLMOD TRUE)
endif()

# The closure of the requested components over their dependencies, dependencies first.
set(_ss_wanted "")
foreach(_c IN LISTS SuiteSparse_FIND_COMPONENTS)
  if(NOT _c IN_LIST _ss_all)
    message(FATAL_ERROR "FindSuiteSparse: unknown component '${_c}' (known: ${_ss_all})")
  endif()
  list(APPEND _ss_wanted ${_ss_deps_${_c}} ${_c})
endforeach()
set(_ss_ordered "")
foreach(_c IN LISTS _ss_all)
  if(_c IN_LIST _ss_wanted)
    list(APPEND _ss_ordered ${_c})
  endif()
endforeach()

find_path(SuiteSparse_INCLUDE_DIR SuiteSparse_config.h PATH_SUFFIXES suitesparse
          DOC "Directory holding SuiteSparse_config.h and the other SuiteSparse headers")
mark_as_advanced(SuiteSparse_INCLUDE_DIR)

foreach(_c IN LISTS _ss_ordered)
  find_library(SuiteSparse_${_c}_LIBRARY NAMES ${_ss_lib_${_c}}
               DOC "SuiteSparse ${_c} library")
  mark_as_advanced(SuiteSparse_${_c}_LIBRARY)
  set(SuiteSparse_${_c}_FOUND FALSE)
  if(SuiteSparse_INCLUDE_DIR AND SuiteSparse_${_c}_LIBRARY
     AND EXISTS "${SuiteSparse_INCLUDE_DIR}/${_ss_header_${_c}}")
    set(SuiteSparse_${_c}_FOUND TRUE)
    foreach(_d IN LISTS _ss_deps_${_c})
      if(NOT SuiteSparse_${_d}_FOUND)
        set(SuiteSparse_${_c}_FOUND FALSE)
      endif()
    endforeach()
  endif()
endforeach()

# "#define NAME 5" -> 5, or empty when the header does not define NAME.
function(_ss_read_define header name out)
  set(_v "")
  if(EXISTS "${header}")
    file(STRINGS "${header}" _line REGEX "^#define[ \t]+${name}[ \t]+[0-9]+")
    if(_line)
      string(REGEX REPLACE "^#define[ \t]+${name}[ \t]+([0-9]+).*" "\\1" _v "${_line}")
    endif()
  endif()
  set(${out} "${_v}" PARENT_SCOPE)
endfunction()

set(SuiteSparse_VERSION "")
if(SuiteSparse_INCLUDE_DIR)
  set(_h "${SuiteSparse_INCLUDE_DIR}/SuiteSparse_config.h")
  _ss_read_define("${_h}" SUITESPARSE_MAIN_VERSION _major)
  _ss_read_define("${_h}" SUITESPARSE_SUB_VERSION _minor)
  _ss_read_define("${_h}" SUITESPARSE_SUBSUB_VERSION _patch)
  if(NOT _major STREQUAL "")
    set(SuiteSparse_VERSION "${_major}.${_minor}.${_patch}")
  endif()
  # CHOLMOD 3 keeps its version in cholmod_core.h, CHOLMOD 4 and later in cholmod.h.
  foreach(_h cholmod.h cholmod_core.h)
    _ss_read_define("${SuiteSparse_INCLUDE_DIR}/${_h}" CHOLMOD_MAIN_VERSION _major)
    if(NOT _major STREQUAL "")
      _ss_read_define("${SuiteSparse_INCLUDE_DIR}/${_h}" CHOLMOD_SUB_VERSION _minor)
      _ss_read_define("${SuiteSparse_INCLUDE_DIR}/${_h}" CHOLMOD_SUBSUB_VERSION _patch)
      set(SuiteSparse_CHOLMOD_VERSION "${_major}.${_minor}.${_patch}")
      break()
    endif()
  endforeach()
endif()

find_package_handle_standard_args(SuiteSparse
  REQUIRED_VARS SuiteSparse_INCLUDE_DIR
  VERSION_VAR SuiteSparse_VERSION
  HANDLE_COMPONENTS)

if(SuiteSparse_FOUND)
  foreach(_c IN LISTS _ss_ordered)
    if(SuiteSparse_${_c}_FOUND AND NOT TARGET SuiteSparse::${_c})
      add_library(SuiteSparse::${_c} UNKNOWN IMPORTED)
      set_target_properties(SuiteSparse::${_c} PROPERTIES
        IMPORTED_LOCATION "${SuiteSparse_${_c}_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${SuiteSparse_INCLUDE_DIR}")
      set(_links "")
      foreach(_d IN LISTS _ss_deps_${_c})
        list(APPEND _links SuiteSparse::${_d})
      endforeach()
      if(_links)
        set_target_properties(SuiteSparse::${_c} PROPERTIES INTERFACE_LINK_LIBRARIES "${_links}")
      endif()
    endif()
  endforeach()
endif()

unset(_ss_wanted)
unset(_ss_ordered)
