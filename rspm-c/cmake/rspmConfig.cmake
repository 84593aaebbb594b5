# find_package(rspm) for an installed librspm (scripts/install-c.sh): the imported targets
#   rspm::rspm         the shared library (librspm.so)
#   rspm::rspm_static  the static library (librspm.a) with the system libraries it needs
# both with rspm.h and rspm.hpp on their include path.
get_filename_component(_rspm_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)

if(NOT TARGET rspm::rspm)
  add_library(rspm::rspm SHARED IMPORTED)
  set_target_properties(rspm::rspm PROPERTIES
    IMPORTED_LOCATION "${_rspm_prefix}/lib/librspm.so"
    IMPORTED_NO_SONAME TRUE
    INTERFACE_INCLUDE_DIRECTORIES "${_rspm_prefix}/include")
endif()

if(NOT TARGET rspm::rspm_static)
  add_library(rspm::rspm_static STATIC IMPORTED)
  set_target_properties(rspm::rspm_static PROPERTIES
    IMPORTED_LOCATION "${_rspm_prefix}/lib/librspm.a"
    INTERFACE_INCLUDE_DIRECTORIES "${_rspm_prefix}/include"
    INTERFACE_LINK_LIBRARIES "gcc_s;util;rt;pthread;m;dl")
endif()

unset(_rspm_prefix)
