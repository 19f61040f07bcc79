# find_package(motionforce CONFIG): the imported target motionforce::motionforce, the C
# library (libmotionforce_c.so, include/motionforce.h) installed inside the Python package.
# `python -m motionforce.c --cmake-dir` prints this folder: pass it as motionforce_DIR, or
# its package's c/ folder in CMAKE_PREFIX_PATH. The target carries an rpath to the
# library's folder, so that a program finds it where it is installed.
get_filename_component(_motionforce_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." REALPATH)
set(_motionforce_library "${_motionforce_prefix}/lib/libmotionforce_c.so")
if(NOT EXISTS "${_motionforce_library}" OR NOT EXISTS "${_motionforce_prefix}/include/motionforce.h")
  set(motionforce_FOUND FALSE)
  set(motionforce_NOT_FOUND_MESSAGE
      "no C library at ${_motionforce_library}: this motionforce was installed without it")
  return()
endif()
if(NOT TARGET motionforce::motionforce)
  add_library(motionforce::motionforce SHARED IMPORTED)
  set_target_properties(motionforce::motionforce PROPERTIES
    IMPORTED_LOCATION "${_motionforce_library}"
    IMPORTED_SONAME "libmotionforce_c.so"
    INTERFACE_INCLUDE_DIRECTORIES "${_motionforce_prefix}/include"
    INTERFACE_LINK_OPTIONS "LINKER:-rpath,${_motionforce_prefix}/lib")
endif()
set(motionforce_INCLUDE_DIRS "${_motionforce_prefix}/include")
set(motionforce_LIBRARIES motionforce::motionforce)
unset(_motionforce_library)
unset(_motionforce_prefix)
